"""Locate the shipped data directories (robots/, worlds/, campaigns/) in a checkout and in an
installed wheel."""

from __future__ import annotations

from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent


def data_dir(name: str) -> Path:
    """Return the directory of shipped data called ``name`` ("robots", "worlds" or "campaigns").

    A wheel carries the data inside the package (``tnapf_sim/_data``); a source checkout or an
    editable install has it at the repository's top level. The top level is only trusted when it
    is this project's checkout: in site-packages a sibling ``worlds/`` may belong to anything.
    """
    if name not in ("robots", "worlds", "campaigns"):
        raise ValueError(f"unknown data directory {name!r}; expected 'robots', 'worlds' or 'campaigns'")
    packaged = _PACKAGE_DIR / "_data" / name
    if packaged.is_dir():
        return packaged
    checkout = _PACKAGE_DIR.parent
    if (checkout / "pyproject.toml").is_file() and (checkout / name).is_dir():
        return checkout / name
    raise FileNotFoundError(f"data directory {name!r} not found next to or inside {_PACKAGE_DIR}")


def available_campaigns() -> list[str]:
    """Names of the campaign specs shipped in ``campaigns/`` (``robustness``, ...)."""
    return sorted(p.stem for p in data_dir("campaigns").glob("*.yaml"))


def resolve_campaign(name_or_path: str | Path) -> Path:
    """The file of a shipped campaign given by name (``corridor_floors``, with or without
    ``.yaml``) or of a campaign spec given by path.

    A name with a folder in it, or one that names an existing file, is a path: a spec of one's own
    is never shadowed by a shipped one. Anything else is looked up among the shipped campaigns, so
    the names work from any folder and after a non-editable install, where the files live only
    inside the package.

    Raises:
        InputFileError: one line: the path is not a file, or the name is none of the shipped ones
            (listing them, with the closest as a "did you mean").
    """

    from tnapf_sim.errors import InputFileError, suggest

    text = str(name_or_path)
    candidate = Path(text)
    if candidate.exists() or len(candidate.parts) > 1:
        if candidate.is_dir():
            raise InputFileError(f"{candidate}: is a folder, not a campaign spec")
        if not candidate.is_file():
            # campaigns/x.yaml from outside the checkout: the shipped x may be what was meant
            shipped = available_campaigns()
            hint = f"; did you mean the shipped {candidate.stem!r}?" if candidate.stem in shipped else ""
            raise InputFileError(f"{candidate}: campaign spec not found{hint}")
        return candidate
    names = available_campaigns()
    stem = candidate.stem if candidate.suffix in (".yaml", ".yml") else text
    if stem in names:
        return data_dir("campaigns") / f"{stem}.yaml"
    hint = suggest(stem, names)
    raise InputFileError(
        f"unknown campaign {text!r}: not a file, nor a shipped campaign ({', '.join(names)}){hint}"
    )
