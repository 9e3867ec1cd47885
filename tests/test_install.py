"""A non-editable install, as clusters install: the wheel runs outside the repository."""

from __future__ import annotations

import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_wheel_carries_the_configs_and_runs_chapter2_outside_the_repository(tmp_path):
    source = tmp_path / "source"  # a copy: building writes build/ and *.egg-info into the tree
    shutil.copytree(
        ROOT,
        source,
        ignore=shutil.ignore_patterns(
            ".git", ".venv", "outputs", "build", "*.egg-info", "__pycache__", ".*_cache"
        ),
    )
    wheels = tmp_path / "wheels"
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps",
                            "--no-build-isolation", str(source), "-w", str(wheels)],
                           capture_output=True, text=True, timeout=300)  # fmt: skip
    assert build.returncode == 0, build.stderr
    (wheel,) = wheels.glob("ailc-*.whl")
    site = tmp_path / "site"
    with zipfile.ZipFile(wheel) as z:
        z.extractall(site)
    shipped = sorted(p.relative_to(site / "ailc_cli" / "conf") for p in site.rglob("*.yaml"))
    assert shipped == sorted(p.relative_to(ROOT / "conf") for p in (ROOT / "conf").rglob("*.yaml"))
    # -S: no site-packages processing, so the editable install of this checkout is not seen;
    # the dependencies come from this environment's site-packages, after the wheel
    env = {"PYTHONPATH": f"{site}:{sysconfig.get_paths()['purelib']}", "HOME": str(tmp_path),
           "PATH": "/usr/bin:/bin"}  # fmt: skip
    where = subprocess.run([sys.executable, "-S", "-c", "import ailc_cli.config.checks as c; "
                            "print(c.CONF_DIR)"], cwd=tmp_path, env=env, capture_output=True,
                           text=True, timeout=120)  # fmt: skip
    assert where.stdout.strip() == str(site / "ailc_cli" / "conf"), where.stderr
    run = subprocess.run([sys.executable, "-S", "-m", "ailc_cli", "run", "chapter2",
                          "iterations=2", "dt=2e-3", "hydra.run.dir=run"], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=300)  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "run" / "traces.h5").is_file() and (tmp_path / "run" / "run.json").is_file()
