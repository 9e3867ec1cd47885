"""``hydra/launcher=ray`` as ailc runs it, when the ray extra is installed (``pip install -e
'.[ray]'``: hydra-ray-launcher with ray; docs/cluster.md).

This module stores the plugin's ``ray`` config again, under the same name, with two changes:

- other defaults for ``ray.init`` (:data:`INIT`). The plugin's call ``ray.init(address=None,
  object_store_memory=78643200)`` joins the cluster that ``RAY_ADDRESS`` or
  ``/tmp/ray/ray_current_cluster`` names, and a Ray that died leaves that file behind, so a run
  tries to join a dead cluster; and a given ``object_store_memory`` makes joining a running
  cluster fail (Hydra issue 2893). Here: a Ray of the run's own, started on this machine
  (``address: local``). ``hydra.launcher.ray.init.address=auto`` (or ``HOST:PORT``) joins a
  running cluster instead; the other defaults are already what joining needs;
- the launcher, :class:`AilcRayLauncher`: the plugin's, but it starts Ray itself and then puts
  ailc's signal handlers back, which ``ray.init`` replaces with its own (a SIGTERM then ended
  the driver with SIGABRT, exit 134, instead of ailc's 143).

The plugin's ``_config`` module (never executed twice: Hydra's plugin scan skips modules named
``_*``) is imported first, so this store comes after the plugin's and replaces it.
"""

from typing import Sequence

from hydra.core.config_store import ConfigStore
from hydra.core.utils import JobReturn

from ailc_cli.interrupt import catch_signals

try:
    from hydra_plugins.hydra_ray_launcher._config import RayConf, RayLauncherConf
    from hydra_plugins.hydra_ray_launcher.ray_launcher import RayLauncher
except ImportError:  # the ray extra is not installed: hydra/launcher=ray does not exist
    RayLauncher = None

INIT = {
    "address": "local",  # always a new Ray; "auto" or HOST:PORT joins a running one
    "object_store_memory": None,  # Ray's own (30% of memory, taken as used); null to join
    "num_cpus": None,  # the CPUs Ray finds (one job per CPU); must be null to join
    "include_dashboard": False,  # no dashboard web UI: a faster start
}

if RayLauncher is not None:

    class AilcRayLauncher(RayLauncher):
        """hydra-ray-launcher's launcher, which starts Ray before the plugin would, so that
        ailc's handlers of SIGTERM and SIGINT are installed again after ``ray.init``."""

        def launch(
            self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int
        ) -> Sequence[JobReturn]:
            from hydra_plugins.hydra_ray_launcher._launcher_util import start_ray

            start_ray(self.ray_cfg.init)  # the plugin's own, which it skips when Ray runs
            catch_signals()
            return super().launch(job_overrides, initial_job_idx)

    ConfigStore.instance().store(
        group="hydra/launcher",
        name="ray",
        node=RayLauncherConf(_target_=f"{__name__}.AilcRayLauncher", ray=RayConf(init=dict(INIT))),
    )
