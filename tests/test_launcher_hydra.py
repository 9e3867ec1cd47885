"""Hydra's own launcher test suites, run against ``hydra/launcher=ailc``: it runs any Hydra task
function as Hydra's launchers must (hydra.test_utils.launcher_common_tests)."""

from __future__ import annotations

import pytest
from hydra import version
from hydra.core.plugins import Plugins
from hydra.plugins.launcher import Launcher
from hydra.plugins.sweeper import Sweeper
from hydra.test_utils.launcher_common_tests import IntegrationTestSuite, LauncherTestSuite
from pytest import mark

from hydra_plugins.ailc_launcher.ailc_launcher import AilcLauncher
from hydra_plugins.ailc_sweeper.ailc_sweeper import AilcSweeper


@pytest.fixture(autouse=True)
def hydras_default_version_base():
    """Hydra's suites expect Hydra's default version base (jobs change directory); ailc's
    in-process tests that ran before set 1.3 in Hydra's singleton."""
    base = version.VersionBase.instance()
    saved, base.version_base = base.version_base, version._UNSPECIFIED_
    yield
    base.version_base = saved


def test_discovery() -> None:
    assert AilcLauncher.__name__ in [x.__name__ for x in Plugins.instance().discover(Launcher)]
    assert AilcSweeper.__name__ in [x.__name__ for x in Plugins.instance().discover(Sweeper)]


@mark.parametrize("launcher_name, overrides", [("ailc", [])])
class TestAilcLauncher(LauncherTestSuite):
    pass


@mark.parametrize("task_launcher_cfg, extra_flags", [({}, ["-m", "hydra/launcher=ailc"])])
class TestAilcLauncherIntegration(IntegrationTestSuite):
    pass


@mark.parametrize("launcher_name, overrides", [("basic", ["hydra/sweeper=ailc"])])
class TestAilcSweeperWithTheBasicLauncher(LauncherTestSuite):
    pass
