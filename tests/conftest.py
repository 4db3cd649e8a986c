import contextlib
import fcntl
import importlib.util
import io
import json
import os
import shutil
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
#: The Moving AI files the tests use, shipped with them (see tests/data/movingai/README.md).
MOVINGAI = ROOT / "tests" / "data" / "movingai"


def script(name: str):
    """``scripts/NAME.py`` loaded as a module (the scripts are not a package)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


if os.environ.get("PYTEST_XDIST_WORKER"):
    # Each test process shares the cores with its siblings, as a sweep's workers do: one compiled
    # thread (the commands a test launches inherit it) and one ray-cast thread each, or both
    # processes' threads fight over the same cores. Results are the same on any thread count.
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    from tnapf_sim.sim.lidar import share_the_cores

    share_the_cores(1)


@pytest.fixture(scope="session", autouse=True)
def generated_worlds_kept_in_the_session(tmp_path_factory):
    """Generated worlds (``barn:3``) are written to this session's folder, not to the user's
    cache; commands the tests launch inherit the setting."""
    from tnapf_sim.world.world_files import CACHE_ENV

    before = os.environ.get(CACHE_ENV)
    os.environ[CACHE_ENV] = str(tmp_path_factory.getbasetemp() / "generated_worlds")
    yield
    if before is None:
        os.environ.pop(CACHE_ENV, None)
    else:
        os.environ[CACHE_ENV] = before


@pytest.fixture(scope="session", autouse=True)
def built_maps_kept_in_the_session(tmp_path_factory):
    """Maps built through a navigation run are kept in one folder for the session (both test
    processes and every command and worker they start), so a command that maps the corridor as
    another test's command did takes that map (tnapf_sim/nav/map_store.py); the mapping tests
    themselves call the filter and always map."""
    from tnapf_sim.nav.map_store import MAP_CACHE_ENV

    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent
    before = os.environ.get(MAP_CACHE_ENV)
    os.environ[MAP_CACHE_ENV] = str(root / "built_maps")
    yield
    if before is None:
        os.environ.pop(MAP_CACHE_ENV, None)
    else:
        os.environ[MAP_CACHE_ENV] = before


@pytest.fixture(scope="session")
def movingai_dir() -> Path:
    if not MOVINGAI.is_dir():
        pytest.fail(f"Moving AI benchmark data expected at {MOVINGAI}")
    return MOVINGAI


def _kernel_cache_is_cold() -> bool:
    """Whether some compiled module has no numba cache index yet (a fresh clone or install).
    Helpers compiled only inlined into others (``inline="always"``) have no cache of their own."""
    package = ROOT / "tnapf_sim"
    for source in package.rglob("*.py"):
        text = source.read_text()
        cached = text.count("@njit(cache=True") - text.count('@njit(cache=True, inline="always")')
        if cached and not any((source.parent / "__pycache__").glob(f"{source.stem}.*.nbi")):
            return True
    return False


#: Far more than compiling every kernel takes on a slow machine (about 75 s a group on 2 cores).
COMPILE_TIMEOUT_S = 1200


def pytest_configure(config):
    """On a cold numba cache, compile the kernels once here, before any test process starts.

    Without this, both xdist workers and every command a test launches compile the same kernels
    at the same time before the first of them has written the cache (minutes, on 2 cores). Two
    processes compile half each (tests/precompile.py); the workers (they have ``workerinput``)
    find the cache written.
    """
    if hasattr(config, "workerinput") or not _kernel_cache_is_cold():
        return
    import subprocess
    import sys

    from tests.precompile import GROUPS

    runs = [
        subprocess.Popen(
            [sys.executable, "-m", "tests.precompile", group],
            cwd=ROOT,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        for group in GROUPS
    ]
    for group, run in zip(GROUPS, runs, strict=True):
        try:
            output, _ = run.communicate(timeout=COMPILE_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            for other in runs:
                other.kill()
            message = f"compiling the kernels ({group}) took over {COMPILE_TIMEOUT_S} s"
            raise pytest.UsageError(message) from None
        if run.returncode != 0:
            raise pytest.UsageError(f"compiling the kernels ({group}) failed:\n{output[-3000:]}")


class Done:
    """What a command ended with, run in this process: as subprocess.CompletedProcess has it."""

    def __init__(self, returncode: int, stdout: str, stderr: str) -> None:
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr

    def __repr__(self) -> str:
        return f"Done({self.returncode}, stderr={self.stderr[-500:]!r})"


def call(main, argv, capsys) -> Done:
    """``main(argv)`` in this process, as its command line would run it: (status, stdout, stderr).
    argparse's own exits (``--help``, a bad flag) are statuses too, as in a shell."""
    capsys.readouterr()
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    out = capsys.readouterr()
    return Done(code, out.out, out.err)


def captured(main, argv) -> Done:
    """:func:`call` where no ``capsys`` is at hand (a module's fixture): the output is taken
    from sys.stdout and sys.stderr while ``main`` runs."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    return Done(code, out.getvalue(), err.getvalue())


def tnapf_sim(*args) -> Done:
    """``tnapf-sim ARGS...`` in this process, its output captured (for a module's fixture)."""
    from tnapf_sim.cli import main

    return captured(main, args)


@pytest.fixture
def tnapf_sim_cli(capsys, monkeypatch):
    """``tnapf-sim ARGS...`` run in this process through ``tnapf_sim.cli.main`` (help lines
    unwrapped at 200 columns, as the subprocess tests had them, so phrases can be looked for)."""
    from tnapf_sim.cli import main

    monkeypatch.setenv("COLUMNS", "200")
    return lambda *args: call(main, args, capsys)


# -- what several test files share: made once per test session, by whichever worker asks first ------


def shared_folder(tmp_path_factory, name: str, make: Callable[[Path], None]) -> Path:
    """A folder ``make(folder)`` fills, made once per test session and shared by the xdist
    workers (their base temporary folders have one parent, per session): the first to ask makes
    it under a lock, the others wait for it and read it. Readers must not change it (copy what
    a command would write into). A ``make`` that raises leaves nothing, and the next to ask tries
    again (and fails as it did)."""
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent
    (root / "session").mkdir(exist_ok=True)
    folder = root / "session" / name
    with open(root / "session" / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            if not folder.is_dir():
                partial = folder.with_name(f"{name}.partial")
                shutil.rmtree(partial, ignore_errors=True)
                partial.mkdir()
                make(partial)
                partial.rename(folder)
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)
    return folder


def shared_command(tmp_path_factory, name: str, *args) -> tuple[Done, Path]:
    """``tnapf-sim ARGS...`` run once per test session in a shared folder (see
    :func:`shared_folder`), where ``{out}`` in an argument stands for that folder: what it
    ended with, and the folder."""

    def make(folder: Path) -> None:
        done = tnapf_sim(*(str(a).replace("{out}", str(folder)) for a in args))
        (folder / "done.json").write_text(json.dumps(vars(done)))

    folder = shared_folder(tmp_path_factory, name, make)
    return Done(**json.loads((folder / "done.json").read_text())), folder


#: The corridor's Table 3 run as README's first command runs it (seed 0, every default), also
#: recorded (frames small, to be quick) and logged: the run the golden file, the figure, video,
#: log and report tests read.
CORRIDOR_RUN = (
    "run", "--world", "corridor", "--seed", "0", "--out", "{out}/run", "--record", "{out}/run.mp4",
    "--fps", "10", "--frame-size", "320x160", "--log", "{out}/run.mcap",
)  # fmt: skip


@pytest.fixture(scope="session")
def corridor_run_dir(tmp_path_factory) -> Path:
    """The folder of :data:`CORRIDOR_RUN`'s outputs (``run/`` with metrics.json, paths.png,
    mapping.png, map.yaml and trajectories/; ``run.mp4``; ``run.mcap``), run once per session.
    Read it only: copy what a test writes beside it."""
    done, folder = shared_command(tmp_path_factory, "corridor_run", *CORRIDOR_RUN)
    assert done.returncode == 0, done.stderr
    return folder


@pytest.fixture(scope="session")
def shared(tmp_path_factory):
    """``shared(name, make) -> folder``: :func:`shared_folder` for this session."""
    return lambda name, make: shared_folder(tmp_path_factory, name, make)


#: Seconds each test file took in a whole run (scripts/test_durations.py writes it).
DURATIONS = ROOT / "tests" / "durations.json"


def _file_seconds() -> dict[str, float]:
    try:
        return {str(k): float(v) for k, v in json.loads(DURATIONS.read_text()).items()}
    except (OSError, ValueError, AttributeError):
        return {}  # no hint: the files run in their own order


#: Files whose tests share nothing costly within the file (each documented page is a session of
#: its own; what pages share is made once per session, see :func:`shared_folder`), so their tests
#: are handed out one by one rather than the file whole.
SPLIT_FILES = {"tests/docs/test_docs_commands.py"}


def pytest_collection_modifyitems(config, items):
    """A test that reads the shared corridor run needs the whole run: a system test (slow).

    How the two processes share the run (pyproject's ``--dist loadgroup``): each takes a file
    at a time, so the fixtures a file builds once are built once (a file of :data:`SPLIT_FILES`
    a test at a time), and the files are handed out longest first, as tests/durations.json has
    them, so that no long file handed out last leaves one process working alone at the end. A
    file's tests keep their order, and files of equal length theirs."""
    for item in items:
        if "corridor_run_dir" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.slow)
        path = item.nodeid.split("::", 1)[0]
        if path not in SPLIT_FILES:
            item.add_marker(pytest.mark.xdist_group(path))
    seconds = _file_seconds()
    items.sort(key=lambda item: -seconds.get(item.nodeid.split("::", 1)[0], 0.0))
