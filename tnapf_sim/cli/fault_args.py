"""``--faults FILE`` and ``--fault KEY=VALUE`` as ``tnapf-sim run`` reads them."""

from __future__ import annotations

import argparse
from pathlib import Path


def fault_setting(text: str) -> tuple[str, object]:
    """One ``--fault KEY=VALUE``: the dotted key and its value (argparse's type; see
    ``config_tree.parse_setting``)."""
    from tnapf_sim.config_tree import parse_setting

    try:
        return parse_setting(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"{exc} (e.g. lidar.dropout=0.2)") from None


def load_faults(path: Path):
    """A FaultsConfig from a file with a top-level ``faults:`` section (one-line errors naming
    the file and the key path)."""
    from tnapf_sim.config_tree import ConfigError, build
    from tnapf_sim.sim.faults import FaultsConfig
    from tnapf_sim.yaml_reader import read_data

    data = read_data(path)
    if not isinstance(data, dict) or set(data) != {"faults"}:
        if data is None:
            found = "an empty file"
        elif isinstance(data, dict):
            found = "keys " + ", ".join(map(str, data)) if data else "an empty mapping"
        else:
            found = f"a {type(data).__name__}"
        raise ConfigError(f"{path}: expected one top-level key 'faults:', found {found}")
    try:
        return build(FaultsConfig, data["faults"] or {}, "faults")
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def with_settings(faults, settings):
    """``faults`` with each ``--fault KEY=VALUE`` set (checked as a whole afterwards)."""
    from tnapf_sim.config_tree import ConfigError, build, set_dotted, to_data
    from tnapf_sim.sim.faults import FaultsConfig

    data = to_data(faults)
    for key, value in settings:
        try:
            data = set_dotted(data, key, value, "faults")
        except ConfigError as exc:
            raise ConfigError(f"--fault {exc}") from None
    try:
        return build(FaultsConfig, data, "faults")
    except ConfigError as exc:
        raise ConfigError(f"--fault: {exc}") from None
