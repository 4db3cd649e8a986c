"""The hill climb shared by the compiled scan matchers (gmapping-lite's and the map localiser's).

Both matchers refine a pose the same way and differ only in how a pose is scored, so the climb
takes the score as a compiled function: ``score(x, y, yaw, *args)`` returning a tuple whose first
element is the value to maximise. numba specialises the climb for each score function, so the call
costs what a hand-written copy did.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def pose_move(x: float, y: float, a: float, m: int, lstep: float, astep: float):
    """Candidate ``m`` (0-5) of a hill-climb step: +x, -x, +y, -y, +yaw, -yaw."""
    if m == 0:
        return x + lstep, y, a
    if m == 1:
        return x - lstep, y, a
    if m == 2:
        return x, y + lstep, a
    if m == 3:
        return x, y - lstep, a
    if m == 4:
        return x, y, a + astep
    return x, y, a - astep


@njit(cache=True, inline="always")
def hill_climb(score, args, x, y, a, lstep, astep, iterations):
    """gmapping's greedy climb: of the six moves of +-lstep in x and y and +-astep in yaw take the
    best one that improves the score; when none does, halve both steps; stop when ``iterations``
    step sizes (lstep down to lstep / 2^(iterations - 1)) have been tried. gmapping's own
    ``iterations`` counts the halvings after the first size, one fewer. Returns the pose reached.
    """
    best = score(x, y, a, *args)[0]
    ls = lstep
    as_ = astep
    halvings = 0
    # each pass either improves the score or halves the steps; the bound only guards against a
    # score that keeps improving by rounding noise
    for _ in range(64 * (iterations + 1)):
        if halvings >= iterations:
            break
        moved = False
        cx, cy, ca, cs = x, y, a, best
        for m in range(6):
            tx, ty, ta = pose_move(x, y, a, m, ls, as_)
            s = score(tx, ty, ta, *args)[0]
            if s > cs:
                cx, cy, ca, cs = tx, ty, ta, s
                moved = True
        if moved:
            x, y, a, best = cx, cy, ca, cs
        else:
            ls *= 0.5
            as_ *= 0.5
            halvings += 1
    return x, y, a
