"""``--faults FILE`` and ``--fault KEY=VALUE`` as ``tnapf-sim run`` reads them."""

from __future__ import annotations

import argparse
from pathlib import Path


def fault_setting(text: str) -> tuple[str, object]:
    """One ``--fault KEY=VALUE``: the dotted key and its YAML value (argparse's type)."""
    import yaml

    key, eq, raw = text.partition("=")
    if not eq or not key.strip() or any(not part for part in key.strip().split(".")):
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, e.g. lidar.dropout=0.2, got {text!r}")
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError:
        raise argparse.ArgumentTypeError(f"the value of {key.strip()} is not valid YAML: {raw!r}") from None
    return key.strip(), value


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
    from tnapf_sim.config_tree import ConfigError, build, to_data
    from tnapf_sim.sim.faults import FaultsConfig

    data = to_data(faults)
    for key, value in settings:
        node = data
        *parents, leaf = key.split(".")
        for part in parents:
            if not isinstance(node.get(part), dict):
                raise ConfigError(f"--fault {key}: faults.{part} is not a section of settings")
            node = node[part]
        node[leaf] = value
    try:
        return build(FaultsConfig, data, "faults")
    except ConfigError as exc:
        raise ConfigError(f"--fault: {exc}") from None
