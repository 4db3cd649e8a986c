"""What every command line shares: help layout, output folders, progress, Ctrl-C."""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import shutil
import signal
import sys
import tempfile
import threading
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

from tnapf_sim.errors import TnapfError, caused_by_ctrl_c

#: Exit status of a command ended by Ctrl-C (128 + SIGINT), as shells report it.
INTERRUPTED = 130
#: The status when the reader of standard output went away (``| head``): a shell's for SIGPIPE.
BROKEN_PIPE = 141


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Every default shown, descriptions kept as written."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        # No "(default: ...)" where the text already gives one, for flags, or for an empty list.
        default = action.default
        # by identity: 0 == False, and a seed of 0 is a default worth showing
        empty = default is None or default is False or default is argparse.SUPPRESS or default == []
        if "default" in text or empty or not action.option_strings:
            return text
        return text + " (default: %(default)s)"


def json_safe(obj):
    """JSON-safe data: non-finite floats (an interval of one sample, an undefined figure) become null."""
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def parser(prog: str, description: str) -> argparse.ArgumentParser:
    return argparse.ArgumentParser(prog=prog, description=description, formatter_class=HelpFormatter)


def add_out(ap: argparse.ArgumentParser, default: str) -> None:
    ap.add_argument("--out", type=Path, default=Path(default), help="output folder")
    ap.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the results of an earlier run in --out, removing those this run does not write "
        "(without it, a folder that holds them is refused before any work is done)",
    )


def _check_writable(folder: Path, flag: str, given: Path) -> None:
    """``folder``'s nearest existing ancestor is a folder this process can create files in;
    errors name ``flag`` and the path ``given`` to it."""
    ancestor = folder
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise TnapfError(f"{flag} {given}: {ancestor} is not a folder")
    try:
        # A real write, not os.access: root passes access checks on read-only file systems.
        probe = tempfile.mkdtemp(prefix=".tnapf-sim-probe-", dir=ancestor)
    except OSError as exc:
        raise TnapfError(f"{flag} {given}: cannot write in {ancestor}: {exc.strerror or exc}") from None
    shutil.rmtree(probe, ignore_errors=True)


def check_out(out: Path, produces: Iterable[str], overwrite: bool, flag: str = "--out") -> None:
    """Refuse, before any work, an output folder that cannot be written or holds earlier results.

    ``produces`` names what the command writes into the folder: a name ending in ``/`` is a
    folder, any other a file (``*`` as in a glob for a family of files). With ``overwrite``, an
    earlier output of the other kind (a folder where a file goes) is still refused, since the
    write would fail only after the work. Nothing is created here: a run that fails later leaves
    no empty folder behind.

    Raises:
        TnapfError: one line naming the flag, the folder and, where it applies, ``--overwrite``.
    """
    if out.exists() and not out.is_dir():
        raise TnapfError(f"{flag} {out}: exists and is not a folder")
    if out.is_dir():
        names = [(name.rstrip("/"), name.endswith("/")) for name in produces]
        for name, folder in names:
            target = out / name
            if "*" not in name and target.exists() and target.is_dir() != folder:
                what = "a folder" if target.is_dir() else "a file"
                raise TnapfError(
                    f"{flag} {out}: {target} is {what}, where this command writes "
                    f"{'a folder' if folder else 'a file'}; remove it or choose another {flag}"
                )
        earlier = sorted(
            name for name, _ in names if (any(out.glob(name)) if "*" in name else (out / name).exists())
        )
        if earlier and not overwrite:
            raise TnapfError(
                f"{flag} {out} already holds an earlier run's {', '.join(earlier)}; pass --overwrite to "
                f"replace them, or choose another {flag}"
            )
    _check_writable(out, flag, out)


def write_outputs(out: Path, produces: Iterable[str], files: dict, inputs: Iterable[Path] = ()) -> None:
    """:func:`~tnapf_sim.atomic.write_files` of a command's ``files`` into ``out``, then the
    removal of the outputs an earlier run left there that this one did not write, so that after
    ``--overwrite`` the folder holds one run's (a replay on a given map does not sit beside the
    earlier run's map and mapping figure). Removed are only: a file ``produces`` names (``*`` as
    in a glob, ``figure10_ratio*.png``), and in a folder it names (``trajectories/``) the files
    with the suffix of one this run wrote there. Never removed: ``inputs`` (what the run read,
    such as the map it replays from that folder), hidden files (a log still being written keeps
    its temporary file there), symbolic links, anything under a linked folder, and subfolders.

    Raises:
        TnapfError: as write_files, or an earlier output that cannot be removed (named).
    """
    from tnapf_sim.atomic import write_files

    write_files(files)
    written = {Path(p).resolve() for p in (*files, *inputs)}
    stale: list[Path] = []
    for name in produces:
        if name.endswith("/"):
            folder = out / name.rstrip("/")
            if folder.is_symlink() or not folder.is_dir():
                continue
            suffixes = {Path(p).suffix for p in files if Path(p).parent.resolve() == folder.resolve()}
            stale += [p for p in folder.iterdir() if p.suffix in suffixes]
        else:
            stale += list(out.glob(name)) if "*" in name else [out / name]
    for path in sorted(stale):
        if path.name.startswith(".") or path.is_symlink() or not path.is_file() or path.resolve() in written:
            continue
        try:
            path.unlink()
        except OSError as exc:
            raise TnapfError(f"cannot remove an earlier run's {path}: {exc.strerror or exc}") from None


def check_out_file(path: Path, flag: str, overwrite: bool, suffixes: Iterable[str] = ()) -> None:
    """Refuse, before any work, an output file that cannot be written where it is named.

    A folder of that name, a missing or wrong suffix (when ``suffixes`` are given), an existing
    file without ``overwrite``, and a folder that cannot be written are each one line naming
    ``flag``. Nothing is created here.

    Raises:
        TnapfError: as above.
    """
    suffixes = tuple(suffixes)
    if suffixes and path.suffix.lower() not in suffixes:
        raise TnapfError(f"{flag} {path}: expected a file name ending in {' or '.join(suffixes)}")
    if path.is_dir():
        raise TnapfError(f"{flag} {path}: is a folder; give a file name inside it")
    if path.exists() and not overwrite:
        raise TnapfError(f"{flag} {path} exists; pass --overwrite to replace it, or choose another name")
    _check_writable(path.parent, flag, path)


def worker_count(prog: str, requested: int, jobs: int) -> int:
    """The workers to start for ``jobs`` jobs: never more than there are jobs (a worker without a
    job is a process that only costs its start), with one line on standard error when that caps
    ``--workers``, and a warning when more are asked for than the machine has cores."""
    cores = os.cpu_count() or 1
    if requested > cores:
        say(prog, f"warning: --workers {requested} is more than this machine's {cores} cores; the "
                  "workers will share them, each job slower")  # fmt: skip
    workers = max(1, min(requested, jobs))
    if workers < requested:
        say(prog, f"--workers {requested} capped at {workers}, the number of jobs")
    return workers


def interactive() -> bool:
    """Whether progress bars are wanted: standard error is a terminal that has a width (a bare
    pseudo-terminal, as ``script`` makes one, is 0 columns wide, where a bar draws nothing and
    the plain lines serve) and this is not CI."""
    if not sys.stderr.isatty() or os.environ.get("CI"):
        return False
    try:
        return os.get_terminal_size(sys.stderr.fileno()).columns > 0
    except (OSError, ValueError):
        return False


def say(prog: str, text: str) -> None:
    """One progress line on standard error when no bar is drawn."""
    print(f"{prog}: {text}", file=sys.stderr, flush=True)


#: How soon a Ctrl-C that came while compiled code was calling into Python is delivered again.
CTRL_C_RETRY_S = 0.05

_resends: list[threading.Timer] = []


def _ctrl_c(signum, frame) -> None:
    """Ctrl-C as Python's own handler has it (KeyboardInterrupt), except while a numba kernel is
    calling back into Python (it fetches objects such as the array type so, every call): an
    exception raised there cannot unwind through the compiled code and crashes the process
    (a segmentation fault seen when Ctrl-C landed in gmapping-lite's matcher). Then the signal is
    sent again a moment later, when the kernel has returned."""
    while frame is not None:
        if f"{os.sep}numba{os.sep}" in frame.f_code.co_filename:
            timer = threading.Timer(CTRL_C_RETRY_S, os.kill, (os.getpid(), signal.SIGINT))
            timer.daemon = True
            _resends.append(timer)
            timer.start()
            return
        frame = frame.f_back
    raise KeyboardInterrupt


@contextlib.contextmanager
def _safe_ctrl_c() -> Iterator[None]:
    """:func:`_ctrl_c` as the SIGINT handler while a command runs, where Python's default one is
    in place (an embedding program's own handler is left alone)."""
    mine = threading.current_thread() is threading.main_thread() and (
        signal.getsignal(signal.SIGINT) is signal.default_int_handler
    )
    if mine:
        signal.signal(signal.SIGINT, _ctrl_c)
    try:
        yield
    finally:
        if mine:
            # a Ctrl-C still to be sent again belongs to this command, which is over
            while _resends:
                _resends.pop().cancel()
            signal.signal(signal.SIGINT, signal.default_int_handler)


def reader_gone() -> int:
    """What a command does when its standard output is a pipe whose reader has closed it (``|
    head``): nothing more is written there (standard output goes to the null device, so that
    Python's own flush at exit cannot fail again), and the status is :data:`BROKEN_PIPE`, as a
    shell reports a program that SIGPIPE ended."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # no file descriptor behind sys.stdout
        pass
    return BROKEN_PIPE


def guarded(prog: str, main: Callable[[], int]) -> int:
    """Run ``main``; Ctrl-C ends with one line and status 130 (outputs are written whole or not
    at all, so none is left half-written); a closed pipe on standard output ends it quietly with
    status 141 (:func:`reader_gone`)."""
    try:
        with _safe_ctrl_c():
            status = main()
            # what is still buffered goes now, while a closed pipe can be answered here, not by
            # Python's own flush at exit (an "Exception ignored" message and status 120)
            sys.stdout.flush()
            return status
    except BrokenPipeError:
        return reader_gone()
    except BaseException as exc:
        if not caused_by_ctrl_c(exc):
            raise
        print(f"{prog}: interrupted; no output file is left half-written", file=sys.stderr)
        return INTERRUPTED


class Progress:
    """What a long command is doing: a bar on simulated (or counted) progress in a terminal, one
    plain line per stage otherwise. Stages are announced with :meth:`stage`; :meth:`tick` moves the
    bar to an absolute position."""

    def __init__(self, prog: str, unit: str = "sim s", bar: bool | None = None) -> None:
        self.prog = prog
        self.unit = unit
        self.use_bar = interactive() if bar is None else bar
        self._bar = None

    def stage(self, text: str, total: float | None = None) -> None:
        self.close()
        if not self.use_bar:
            say(self.prog, text)
            return
        from tqdm import tqdm

        fmt = "{desc}: {n:.0f} {unit} [{elapsed}]" if total is None else None
        self._bar = tqdm(desc=text, total=total, unit=self.unit, file=sys.stderr, leave=False, bar_format=fmt)

    def tick(self, position: float) -> None:
        if self._bar is not None and position > self._bar.n:
            self._bar.update(position - self._bar.n)

    def advance(self, count: float = 1) -> None:
        if self._bar is not None:
            self._bar.update(count)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def as_flags(exc: Exception, keys) -> ValueError:
    """A library error about a setting (its message starts with the setting's name, ``maps must
    be >= 1``) as the command line says it: the flag in the name's place (``--maps must be ...``).
    Names are those of ``keys``; an error about none of them is kept as it is."""
    text = str(exc)
    for key in sorted(keys, key=len, reverse=True):
        flag = "--" + key.replace("_", "-")
        for word in (f"{key} and ", f"and {key} "):
            text = text.replace(word, word.replace(key, flag))
        if text.startswith((f"{key} ", f"{key}:")):
            text = flag + text[len(key) :]
    return ValueError(text)


def positive_int(text: str) -> int:
    """A whole number of at least 1 (argparse's type)."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number from 1, got {text!r}")
    return value


def planner_names(text: str) -> tuple[str, ...]:
    """``--planners a,b,c`` (argparse's type): distinct names, in order."""
    import argparse

    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names:
        raise argparse.ArgumentTypeError("expected a comma-separated list of planner names")
    if len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"a planner is named twice in {text!r}")
    return names


def planner_option(text: str) -> tuple[str, str, object]:
    """``--planner-option PLANNER.NAME=VALUE`` (argparse's type): (planner, option, parsed value)."""
    from tnapf_sim.planning import parse_option

    planner, dot, rest = text.partition(".")
    try:
        if not dot or not planner.strip() or "=" in planner:
            raise ValueError(text)
        name, value = parse_option(rest)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected PLANNER.NAME=VALUE, e.g. tnapf.heuristic=octile, got {text!r}"
        ) from None
    return planner.strip(), name, value
