"""A config as YAML text: :func:`to_yaml` writes what ``OmegaConf.to_yaml`` writes, emitted by
libyaml (PyYAML's C emitter) instead of PyYAML's Python one, about 3× faster. A short job
writes its config four times (``config.yaml``, ``.hydra/``'s three files): ~8 ms of a 60 ms
job. The text is OmegaConf's, character for character: the same container, dump options and
string representer; a config with a string the two emitters may write differently (a character
beyond the Basic Multilingual Plane, a control, a tab, a line separator, a space before a line
break, a long key) is written by OmegaConf's
(tests/test_run_records.py checks every experiment's configs and Hydra node, and strings that
quote, fold or escape)."""

from __future__ import annotations

import re

import yaml
from omegaconf import OmegaConf
from omegaconf._utils import OmegaConfDumper, get_omega_conf_dumper

# what both emitters write alike: printable, in the Basic Multilingual Plane, no tab or
# carriage return and no space before a line break (which the two fold differently in a long
# double-quoted string); a key on one line and short (< 128 bytes), which both write as a
# simple key
_CHARS = "\x20-\x7e\xa0-\u2027\u202a-\ud7ff\ue000-\ufefe\uff00-\ufffd"
_PLAIN = re.compile(f"[\n{_CHARS}]*")
_KEY = re.compile(f"[{_CHARS}]*")


class _Dumper(yaml.CDumper):
    """PyYAML's C dumper with OmegaConf's representer of strings (quoted where they would read
    back as a bool, an int or a float)."""


_Dumper.add_representer(str, OmegaConfDumper.str_representer)


def _plain(data) -> bool:
    """Whether every string of ``data`` (keys included) is of :data:`_PLAIN`."""
    if isinstance(data, str):
        return _PLAIN.fullmatch(data) is not None and " \n" not in data
    if isinstance(data, dict):
        return all((not isinstance(k, str) or (_KEY.fullmatch(k) and len(k.encode()) <= 100))
                   and _plain(v) for k, v in data.items())  # fmt: skip
    if isinstance(data, list):
        return all(_plain(v) for v in data)
    return True


def container(cfg, resolve: bool = False):
    """The container ``OmegaConf.to_yaml`` writes of a DictConfig or ListConfig."""
    return OmegaConf.to_container(cfg, resolve=resolve, enum_to_str=True)


def dump(data) -> str:
    """The YAML text ``OmegaConf.to_yaml`` writes of a config whose :func:`container` is
    ``data``: libyaml's emitter where its strings allow it."""
    dumper = _Dumper if _plain(data) else get_omega_conf_dumper()
    return yaml.dump(data, default_flow_style=False, allow_unicode=True, sort_keys=False,
                     Dumper=dumper)  # fmt: skip


def to_yaml(cfg, resolve: bool = False) -> str:
    """``OmegaConf.to_yaml(cfg, resolve=resolve)`` of a DictConfig or ListConfig."""
    return dump(container(cfg, resolve))
