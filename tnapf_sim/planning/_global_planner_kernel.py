"""Compiled re-implementation of ROS 1 navigation's global_planner (the paper's Table 3 baseline).

Written from global_planner's documented behaviour and its source (ros-planning/navigation):
the A* and Dijkstra expanders, the quadratic and simple potential calculators, and the gradient
and grid path extractors, on a costmap_2d cost grid. The arithmetic follows the original where it
changes results: potentials are 32-bit floats, a cell's cost plus the neutral cost is passed on
as an unsigned char (so it wraps above 255), the open list is ordered by the same binary-heap
algorithm as libstdc++'s ``std::push_heap`` / ``std::pop_heap`` (so ties are broken alike), and the
grid-path fallback of the gradient descent compares against a potential truncated to an int.

Coordinates are global_planner's map coordinates: x is the column, y the row, cell centres at
integers, index ``x + nx * y`` (our row-major order, row 0 at the bottom as in ROS).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

POT_HIGH = np.float32(1.0e10)
_PRIORITY_BUF_SIZE = 10000
_INVSQRT2 = 0.707106781
_INT_MIN = -2147483648


@njit(cache=True, inline="always")
def _as_uchar(value):
    # C++'s conversion of an int to the unsigned char parameter of calculatePotential.
    return np.float32(value & 0xFF)


@njit(cache=True)
def _potential(potential, cost, n, nx, prev_potential, quadratic):
    """PotentialCalculator / QuadraticCalculator::calculatePotential for cell n at cost ``cost``."""
    if not quadratic:
        if prev_potential < 0:
            min_h = min(potential[n - 1], potential[n + 1])
            min_v = min(potential[n - nx], potential[n + nx])
            prev_potential = min(min_h, min_v)
        return np.float32(prev_potential + cost)
    left = potential[n - 1]
    right = potential[n + 1]
    up = potential[n - nx]
    down = potential[n + nx]
    tc = left if left < right else right
    ta = up if up < down else down
    hf = np.float32(cost)
    dc = np.float32(tc - ta)
    if dc < 0:
        dc = -dc
        ta = tc
    if dc >= hf:
        return np.float32(ta + hf)
    d = np.float32(dc / hf)
    v = np.float32(-0.2301 * d * d + 0.5307 * d + 0.7040)
    return np.float32(ta + hf * v)


@njit(cache=True, inline="always")
def _heap_push(hi, hc, size, i, c):
    """``queue.push_back(Index(i, c)); std::push_heap(..., greater1())`` (libstdc++'s __push_heap)."""
    hole = size
    parent = (hole - 1) // 2
    while hole > 0 and hc[parent] > c:
        hi[hole] = hi[parent]
        hc[hole] = hc[parent]
        hole = parent
        parent = (hole - 1) // 2
    hi[hole] = i
    hc[hole] = c
    return size + 1


@njit(cache=True, inline="always")
def _heap_pop(hi, hc, size):
    """``std::pop_heap(..., greater1()); queue.pop_back()`` (libstdc++'s __adjust_heap)."""
    if size <= 1:
        return size - 1
    length = size - 1
    vi = hi[length]
    vc = hc[length]
    hi[length] = hi[0]
    hc[length] = hc[0]
    hole = 0
    child = 0
    while child < (length - 1) // 2:
        child = 2 * (child + 1)
        if hc[child] > hc[child - 1]:  # comp(first[child], first[child - 1]) with greater1
            child -= 1
        hi[hole] = hi[child]
        hc[hole] = hc[child]
        hole = child
    if (length & 1) == 0 and child == (length - 2) // 2:
        child = 2 * (child + 1)
        hi[hole] = hi[child - 1]
        hc[hole] = hc[child - 1]
        hole = child - 1
    parent = (hole - 1) // 2
    while hole > 0 and hc[parent] > vc:
        hi[hole] = hi[parent]
        hc[hole] = hc[parent]
        hole = parent
        parent = (hole - 1) // 2
    hi[hole] = vi
    hc[hole] = vc
    return length


@njit(cache=True)
def astar_potentials(
    costs,
    nx,
    ny,
    start_x,
    start_y,
    end_x,
    end_y,
    cycles,
    lethal,
    neutral,
    unknown,
    quadratic,
    potential,
    computed,
):
    """AStarExpansion::calculatePotentials. Returns (found, expansions)."""
    ns = nx * ny
    hi = np.empty(ns, np.int64)
    hc = np.empty(ns, np.float32)
    start_i = int(start_x) + nx * int(start_y)
    potential[:] = POT_HIGH
    potential[start_i] = 0
    size = _heap_push(hi, hc, 0, start_i, np.float32(0.0))
    goal_i = int(end_x) + nx * int(end_y)
    ex = int(end_x)
    ey = int(end_y)
    cycle = 0
    while size > 0 and cycle < cycles:
        i = hi[0]
        size = _heap_pop(hi, hc, size)
        if i == goal_i:
            return True, cycle
        prev = potential[i]
        for j in range(4):
            if j == 0:
                n = i + 1
            elif j == 1:
                n = i - 1
            elif j == 2:
                n = i + nx
            else:
                n = i - nx
            if n < 0 or n >= ns:
                continue
            if potential[n] < POT_HIGH:
                continue
            c = costs[n]
            if c >= lethal and not (unknown and c == 255):
                continue
            potential[n] = _potential(potential, _as_uchar(int(c) + neutral), n, nx, prev, quadratic)
            computed[n] = True
            x = n % nx
            y = n // nx
            distance = np.float32(abs(ex - x) + abs(ey - y))
            size = _heap_push(hi, hc, size, n, np.float32(potential[n] + distance * np.float32(neutral)))
        cycle += 1
    return False, cycle


@njit(cache=True, inline="always")
def _dijkstra_cost(costs, n, lethal, neutral, factor, unknown):
    """DijkstraExpansion::getCost."""
    c = np.float32(costs[n])
    if c < lethal - 1 or (unknown and c == 255):
        c = np.float32(c * factor + neutral)
        if c >= lethal:
            c = np.float32(lethal - 1)
        return c
    return np.float32(lethal)


@njit(cache=True)
def dijkstra_potentials(
    costs,
    nx,
    ny,
    start_x,
    start_y,
    end_x,
    end_y,
    cycles,
    lethal,
    neutral,
    factor,
    unknown,
    quadratic,
    precise,
    potential,
    computed,
):
    """DijkstraExpansion::calculatePotentials with its three priority blocks. Returns (found, updates)."""
    ns = nx * ny
    bufs = np.empty((3, _PRIORITY_BUF_SIZE), np.int64)
    ends = np.zeros(3, np.int64)
    cur = 0
    nxt = 1
    over = 2
    pending = np.zeros(ns, np.bool_)
    potential[:] = POT_HIGH
    threshold = np.float32(lethal)
    increment = 2 * neutral
    k = int(start_x) + nx * int(start_y)
    seeds = np.empty(8, np.int64)
    if precise:
        dx = start_x - int(start_x)
        dy = start_y - int(start_y)
        dx = math.floor(dx * 100 + 0.5) / 100
        dy = math.floor(dy * 100 + 0.5) / 100
        potential[k] = np.float32(neutral * 2 * dx * dy)
        potential[k + 1] = np.float32(neutral * 2 * (1 - dx) * dy)
        potential[k + nx] = np.float32(neutral * 2 * dx * (1 - dy))
        potential[k + nx + 1] = np.float32(neutral * 2 * (1 - dx) * (1 - dy))
        seeds[:] = (k + 2, k - 1, k + nx - 1, k + nx + 2, k - nx, k - nx + 1, k + nx * 2, k + nx * 2 + 1)
        n_seeds = 8
    else:
        potential[k] = 0
        seeds[:4] = (k + 1, k - 1, k - nx, k + nx)
        n_seeds = 4
    for s in range(n_seeds):
        n = seeds[s]
        if (
            0 <= n < ns
            and not pending[n]
            and _dijkstra_cost(costs, n, lethal, neutral, factor, unknown) < lethal
        ):
            if ends[cur] < _PRIORITY_BUF_SIZE:
                bufs[cur, ends[cur]] = n
                ends[cur] += 1
                pending[n] = True
    start_cell = int(end_x) + nx * int(end_y)
    updates = 0
    cycle = 0
    while cycle < cycles:
        if ends[cur] == 0 and ends[nxt] == 0:
            return False, updates
        for b in range(ends[cur]):
            pending[bufs[cur, b]] = False
        for b in range(ends[cur]):
            n = bufs[cur, b]
            updates += 1
            c = _dijkstra_cost(costs, n, lethal, neutral, factor, unknown)
            if c >= lethal:
                continue
            pot = _potential(potential, _as_uchar(int(c)), n, nx, np.float32(-1.0), quadratic)
            if pot < potential[n]:
                le = np.float32(_INVSQRT2 * _dijkstra_cost(costs, n - 1, lethal, neutral, factor, unknown))
                re = np.float32(_INVSQRT2 * _dijkstra_cost(costs, n + 1, lethal, neutral, factor, unknown))
                ue = np.float32(_INVSQRT2 * _dijkstra_cost(costs, n - nx, lethal, neutral, factor, unknown))
                de = np.float32(_INVSQRT2 * _dijkstra_cost(costs, n + nx, lethal, neutral, factor, unknown))
                potential[n] = pot
                computed[n] = True
                target = nxt if pot < threshold else over
                for j in range(4):
                    if j == 0:
                        m, e = n - 1, le
                    elif j == 1:
                        m, e = n + 1, re
                    elif j == 2:
                        m, e = n - nx, ue
                    else:
                        m, e = n + nx, de
                    if 0 <= m < ns and potential[m] > pot + e:
                        if (
                            not pending[m]
                            and _dijkstra_cost(costs, m, lethal, neutral, factor, unknown) < lethal
                            and ends[target] < _PRIORITY_BUF_SIZE
                        ):
                            bufs[target, ends[target]] = m
                            ends[target] += 1
                            pending[m] = True
        # The blocks swap roles; each keeps its own fill count, so the spent one is emptied.
        ends[cur] = 0
        cur, nxt = nxt, cur
        if ends[cur] == 0:
            threshold = np.float32(threshold + increment)
            cur, over = over, cur
        cycle += 1
        if potential[start_cell] < POT_HIGH:
            break
    return cycle < cycles, updates


@njit(cache=True)
def clear_endpoint(costs, potential, nx, ny, gx, gy, s, neutral, quadratic, margin):
    """Expander::clearEndpoint: give the cells around the goal a potential from their neighbours.

    Every cell within ``s`` of the goal gets one, lethal or not, as in the original. The original
    also reaches past the grid's edge (and, through flat indices, into the next row) for a goal
    within ``s`` cells of it; here cells within ``margin`` of the edge are skipped, so that the
    lethal frame around the map never gets a potential the descent could follow off the map.
    """
    start_cell = gx + nx * gy
    for i in range(-s, s + 1):
        for j in range(-s, s + 1):
            x = gx + i
            y = gy + j
            if x < margin or x >= nx - margin or y < margin or y >= ny - margin:
                continue
            n = start_cell + i + nx * j
            if potential[n] < POT_HIGH:
                continue
            c = int(costs[n]) + neutral  # float c = costs[n] + neutral_cost_, then passed on as uchar
            potential[n] = _potential(potential, _as_uchar(c), n, nx, np.float32(-1.0), quadratic)


@njit(cache=True)
def _grad_cell(potential, n, nx, ns, lethal, gradx, grady):
    """GradientPath::gradCell: the normalised downhill gradient at cell n (cached in gradx/grady)."""
    if gradx[n] + grady[n] > 0.0:
        return
    if n < nx or n > ns - nx:
        return
    cv = potential[n]
    dx = np.float32(0.0)
    dy = np.float32(0.0)
    if cv >= POT_HIGH:
        if potential[n - 1] < POT_HIGH:
            dx = np.float32(-lethal)
        elif potential[n + 1] < POT_HIGH:
            dx = np.float32(lethal)
        if potential[n - nx] < POT_HIGH:
            dy = np.float32(-lethal)
        elif potential[n + nx] < POT_HIGH:
            dy = np.float32(lethal)
    else:
        if potential[n - 1] < POT_HIGH:
            dx += potential[n - 1] - cv
        if potential[n + 1] < POT_HIGH:
            dx += cv - potential[n + 1]
        if potential[n - nx] < POT_HIGH:
            dy += potential[n - nx] - cv
        if potential[n + nx] < POT_HIGH:
            dy += cv - potential[n + nx]
    norm = np.float32(math.hypot(dx, dy))
    if norm > 0:
        norm = np.float32(1.0 / norm)
        gradx[n] = norm * dx
        grady[n] = norm * dy


@njit(cache=True)
def _truncate(value):
    # int minp = potential[stc]: x86 converts an out-of-range float to INT_MIN.
    if value >= 2147483648.0 or value < -2147483648.0:
        return _INT_MIN
    return int(value)


@njit(cache=True)
def gradient_path(potential, nx, ny, start_x, start_y, goal_x, goal_y, lethal, path_step):
    """GradientPath::getPath: from the goal down the potential to the start.

    Returns (ok, points (M, 2) as (x, y) from the goal to the start).
    """
    ns = nx * ny
    gradx = np.zeros(ns, np.float32)
    grady = np.zeros(ns, np.float32)
    out = np.empty((4 * ns + 2, 2), np.float64)
    m = 0
    stc = int(goal_x) + nx * int(goal_y)
    dx = np.float32(goal_x - int(goal_x))
    dy = np.float32(goal_y - int(goal_y))
    c = 0
    while c < ns * 4:
        c += 1
        px = stc % nx + dx
        py = stc // nx + dy
        if abs(px - start_x) < 0.5 and abs(py - start_y) < 0.5:
            out[m, 0] = start_x
            out[m, 1] = start_y
            m += 1
            return True, out[:m].copy()
        if stc < nx or stc > ns - nx:
            return False, out[:m].copy()
        out[m, 0] = np.float32(px)
        out[m, 1] = np.float32(py)
        m += 1
        oscillation = m > 2 and out[m - 1, 0] == out[m - 3, 0] and out[m - 1, 1] == out[m - 3, 1]
        up = stc + nx
        dn = stc - nx
        near_high = (
            potential[stc] >= POT_HIGH
            or potential[stc + 1] >= POT_HIGH
            or potential[stc - 1] >= POT_HIGH
            or potential[up] >= POT_HIGH
            or potential[up + 1] >= POT_HIGH
            or potential[up - 1] >= POT_HIGH
            or potential[dn] >= POT_HIGH
            or potential[dn + 1] >= POT_HIGH
            or potential[dn - 1] >= POT_HIGH
        )
        if near_high or oscillation:
            # Follow the grid: the lowest of the eight neighbours, in the original's order.
            minc = stc
            minp = _truncate(potential[stc])
            for st in (dn - 1, dn, dn + 1, stc - 1, stc + 1, up - 1, up, up + 1):
                if potential[st] < minp:
                    minp = _truncate(potential[st])
                    minc = st
            stc = minc
            dx = np.float32(0.0)
            dy = np.float32(0.0)
            if potential[stc] >= POT_HIGH:
                return False, out[:m].copy()
        else:
            _grad_cell(potential, stc, nx, ns, lethal, gradx, grady)
            _grad_cell(potential, stc + 1, nx, ns, lethal, gradx, grady)
            _grad_cell(potential, up, nx, ns, lethal, gradx, grady)
            _grad_cell(potential, up + 1, nx, ns, lethal, gradx, grady)
            x1 = np.float32((1.0 - dx) * gradx[stc] + dx * gradx[stc + 1])
            x2 = np.float32((1.0 - dx) * gradx[up] + dx * gradx[up + 1])
            x = np.float32((1.0 - dy) * x1 + dy * x2)
            y1 = np.float32((1.0 - dx) * grady[stc] + dx * grady[stc + 1])
            y2 = np.float32((1.0 - dx) * grady[up] + dx * grady[up + 1])
            y = np.float32((1.0 - dy) * y1 + dy * y2)
            if x == 0.0 and y == 0.0:
                return False, out[:m].copy()
            ss = np.float32(path_step / math.hypot(x, y))
            dx = np.float32(dx + x * ss)
            dy = np.float32(dy + y * ss)
            if dx > 1.0:
                stc += 1
                dx = np.float32(dx - 1.0)
            if dx < -1.0:
                stc -= 1
                dx = np.float32(dx + 1.0)
            if dy > 1.0:
                stc += nx
                dy = np.float32(dy - 1.0)
            if dy < -1.0:
                stc -= nx
                dy = np.float32(dy + 1.0)
    return False, out[:m].copy()


@njit(cache=True)
def grid_path(potential, nx, ny, start_x, start_y, end_x, end_y):
    """GridPath::getPath: from the goal to the lowest of the eight neighbours, until the start."""
    ns = nx * ny
    out = np.empty((4 * ns + 2, 2), np.float64)
    cx = np.float32(end_x)
    cy = np.float32(end_y)
    start_index = int(start_x) + nx * int(start_y)
    out[0, 0] = cx
    out[0, 1] = cy
    m = 1
    c = 0
    while int(cx) + nx * int(cy) != start_index:
        min_val = 1e10
        min_x = 0
        min_y = 0
        for xd in range(-1, 2):
            for yd in range(-1, 2):
                if xd == 0 and yd == 0:
                    continue
                x = int(cx + xd)
                y = int(cy + yd)
                index = x + nx * y
                if 0 <= index < ns and potential[index] < min_val:
                    min_val = potential[index]
                    min_x = x
                    min_y = y
        if min_x == 0 and min_y == 0:
            return False, out[:m].copy()
        cx = np.float32(min_x)
        cy = np.float32(min_y)
        out[m, 0] = cx
        out[m, 1] = cy
        m += 1
        if c > ns * 4:
            return False, out[:m].copy()
        c += 1
    return True, out[:m].copy()
