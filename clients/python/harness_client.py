"""The Python side of the harness's external planner protocol (docs/PROTOCOL.md, versions 1 and 2).

Standard library only. Subclass `Planner`, then call `serve(MyPlanner())`:

    from harness_client import Planner, serve

    class Hold(Planner):
        name = "hold"
        def step(self, state):
            return [0.0] * 7          # joint velocities [rad/s], or a dict (see `step`)

    serve(Hold())

The harness starts the program once per run and talks JSON lines over its stdin and stdout;
`serve` hides the framing, and anything printed to stdout by mistake would break it, so
`serve` points `sys.stdout` at stderr while the planner runs (print() to debug freely: stderr
is the planner's log, and its last lines end every error message of a failed run).
"""

import json
import sys
import traceback
from operator import mul

PROTOCOL_VERSION = 2
#: The versions this client reads: 1 (the circle) and 2 (any path; `task.path`, `task.length_m`).
PROTOCOLS = (1, 2)


class Planner:
    """A planner. Override `reset` and `step` (servo mode) or `plan` (plan mode)."""

    #: Reported in `ready`.
    name = "planner"
    version = "0"
    #: "servo": `step` is called every servo tick; "plan": `plan` is called once.
    mode = "servo"
    #: Run in process by the cpharness package, `step` gets the state as the protocol's lists,
    #: as over the pipe; "numpy" asks for numpy arrays filled in place (docs/python.md).
    state_format = "lists"

    def reset(self, hello):
        """A new run: `hello` is the whole `hello` message as a dict."""

    def step(self, state):
        """Servo mode: the command for `state` (a dict). Return the 7 joint velocities
        [rad/s] as a list, or a dict {"qdot_rad_s": [...], "labels": {"singular": True, ...}}
        (docs/PROTOCOL.md: the keys are strict, an unknown one fails the run)."""
        raise NotImplementedError("servo-mode planners override step(state)")

    def plan(self, hello):
        """Plan mode: the whole motion as {"t_s": [...], "q_rad": [[7], ...],
        "qdot_rad_s": [[7], ...] (optional)}, covering 0 to hello["task"]["duration_s"]."""
        raise NotImplementedError("plan-mode planners override plan(hello)")

    def end(self, end):
        """The run is over: `end` has "completed", "error" and "metrics" (runs.csv's)."""


def _send(out, kind, body):
    message = dict(body)
    message["type"] = kind
    # allow_nan=False: NaN and Infinity are not JSON; fail here, with a Python traceback.
    out.write(json.dumps(message, allow_nan=False, separators=(",", ":")) + "\n")
    out.flush()


def serve(planner, stdin=None, stdout=None):
    """Runs `planner` over the protocol until the harness sends `end` or closes stdin."""
    stdin = stdin or sys.stdin
    out = stdout or sys.stdout
    sys.stdout = sys.stderr
    try:
        for line in stdin:
            message = json.loads(line)
            kind = message.get("type")
            if kind == "hello":
                if message.get("protocol") not in PROTOCOLS:
                    raise RuntimeError(
                        "harness speaks protocol %r, this client %r" % (message.get("protocol"), PROTOCOLS)
                    )
                planner.reset(message)
                _send(out, "ready", {"name": planner.name, "version": str(planner.version), "mode": planner.mode})
                if planner.mode == "plan":
                    _send(out, "trajectory", planner.plan(message))
            elif kind == "state":
                command = planner.step(message)
                if not isinstance(command, dict):
                    command = {"qdot_rad_s": [float(v) for v in command]}
                _send(out, "command", command)
            elif kind == "end":
                planner.end(message)
                return
            else:
                raise RuntimeError("unknown message type %r" % kind)
    except Exception as e:  # the harness gets one line, the log the traceback
        traceback.print_exc(file=sys.stderr)
        try:
            _send(out, "error", {"message": "%s: %s" % (type(e).__name__, e)})
        except Exception:
            pass
        sys.exit(1)
    finally:
        sys.stdout = sys.__stdout__


# Small linear algebra for planners that want no numpy.


def mat_vec(a, x):
    """a @ x for a list of rows."""
    return [sum(map(mul, r, x)) for r in a]


def transpose(a):
    return [list(col) for col in zip(*a)]


def solve(a, b):
    """x with a x = b (Gaussian elimination with partial pivoting); a is square."""
    n = len(a)
    m = [list(a[i]) + [b[i]] for i in range(n)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(m[r][c]))
        if abs(m[p][c]) < 1e-300:
            raise ZeroDivisionError("singular matrix")
        m[c], m[p] = m[p], m[c]
        for r in range(c + 1, n):
            f = m[r][c] / m[c][c]
            if f:
                row_r, row_c = m[r], m[c]
                for k in range(c, n + 1):
                    row_r[k] -= f * row_c[k]
    x = [0.0] * n
    for r in range(n - 1, -1, -1):
        x[r] = (m[r][n] - sum(m[r][k] * x[k] for k in range(r + 1, n))) / m[r][r]
    return x


class LeastSquares:
    """The (damped) least-squares inverse of a wide matrix J (rows < columns):
    `apply(v)` = J^T (J J^T + damping^2 I)^-1 v, with J J^T factorised once (Cholesky).
    Raises ZeroDivisionError when J J^T is singular (undamped at a singularity)."""

    def __init__(self, j, damping=0.0):
        self.columns = list(zip(*j))
        n = len(j)
        d2 = damping * damping
        a = [[0.0] * n for _ in range(n)]
        for r in range(n):
            for c in range(r + 1):
                a[r][c] = a[c][r] = sum(map(mul, j[r], j[c])) + (d2 if r == c else 0.0)
        low = [[0.0] * n for _ in range(n)]
        for r in range(n):
            for c in range(r + 1):
                s = a[r][c] - sum(map(mul, low[r][:c], low[c][:c]))
                if r == c:
                    if s <= 1e-24:
                        raise ZeroDivisionError("J J^T is singular")
                    low[r][r] = s ** 0.5
                else:
                    low[r][c] = s / low[c][c]
        self.low = low

    def apply(self, v):
        low, n = self.low, len(self.low)
        y = [0.0] * n
        for r in range(n):
            y[r] = (v[r] - sum(map(mul, low[r][:r], y[:r]))) / low[r][r]
        for r in range(n - 1, -1, -1):
            y[r] = (y[r] - sum(low[k][r] * y[k] for k in range(r + 1, n))) / low[r][r]
        return [sum(map(mul, col, y)) for col in self.columns]


def pinv_apply(j, v, damping=0.0):
    """J^T (J J^T + damping^2 I)^-1 v: the (damped) least-squares joint velocities for v."""
    return LeastSquares(j, damping).apply(v)


def rotation_error(target, actual):
    """R_target R_actual^T as a rotation vector [rad] (the harness's `rotation_error`)."""
    import math

    d = [[sum(target[i][k] * actual[j][k] for k in range(3)) for j in range(3)] for i in range(3)]
    axis = [d[2][1] - d[1][2], d[0][2] - d[2][0], d[1][0] - d[0][1]]
    s = 0.5 * math.sqrt(sum(a * a for a in axis))
    c = 0.5 * (d[0][0] + d[1][1] + d[2][2] - 1.0)
    angle = math.atan2(s, c)
    n = 2.0 * s
    return [0.0, 0.0, 0.0] if n < 1e-15 else [a * angle / n for a in axis]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
