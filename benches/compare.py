"""The paper's closed loop (ASMC-RBF, dt 1e-4 s, controller sampled every step and held) run by
omnismc and by what a user would write instead, side by side in one process.

    pip install '.[bench]' && python benches/compare.py [--t-end 10] [--slow-t-end 1] [--repeat 15]

Prints medians and ratios to omnismc and writes ``benches/compare.json``. Fast peers (omnismc,
numba) run the full horizon, interleaved in shuffled rounds (their ratios are the median of each
round's own: a shared machine's swings hit both sides alike), and so do the Monte Carlo rows
(``--mc-repeat`` rounds); the slow ones (numpy loop, solve_ivp, python-control) run
``--slow-t-end`` seconds and are compared per step (their per-step cost does not depend on the
horizon: every step does the same work).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import random
import statistics
import sys
import time
from pathlib import Path
from typing import Callable, Dict, List, Tuple

import numpy as np

import omnismc

# ---- the model, written from the paper (corrected; see docs/paper.md's errata) --------------------
P = omnismc.RobotParams()
C = P.coefficients()
A1, A2, A3, B1, B2 = C["a1"], C["a2"], C["a3"], C["b1"], C["b2"]
L = P.wheel_distance
LAM = np.array([25.0, 25.0, 58.0])
ETA = np.array([20.0, 20.0, 20.0])
MU, ALPHA = 0.5, 0.05
CENTERS = np.array([-1.0, -0.5, 0.0, 0.5, 1.0])  # neuron j: all five inputs at CENTERS[j]
R0, W0, YAW = 0.3, 2 * math.pi, -0.2 * math.pi
S3 = math.sqrt(3.0)
# B_b⁻¹ = J diag(1/(3 b1), 1/(3 b1), 1/(3 L b2)); B(φ)⁻¹ = B_b⁻¹ R(φ)ᵀ.
J = np.array([[-0.5, S3 / 2, L], [-0.5, -S3 / 2, L], [1.0, 0.0, L]])
BB_INV = J @ np.diag([1 / (3 * B1), 1 / (3 * B1), 1 / (3 * L * B2)])


def reference(t: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    s, c = math.sin(W0 * t), math.cos(W0 * t)
    return (
        np.array([R0 * c, R0 * s, YAW * t]),
        np.array([-R0 * W0 * s, R0 * W0 * c, YAW]),
        np.array([-R0 * W0 * W0 * c, -R0 * W0 * W0 * s, 0.0]),
    )


def plant(x: np.ndarray, u: np.ndarray) -> np.ndarray:
    s, c = math.sin(x[2]), math.cos(x[2])
    fx = -B1 * (u[0] + u[1] - 2 * u[2])
    fy = S3 * B1 * (u[0] - u[1])
    return np.array(
        [
            x[3],
            x[4],
            x[5],
            A1 * x[3] - A2 * x[5] * x[4] + c * fx - s * fy,
            A1 * x[4] + A2 * x[5] * x[3] + s * fx + c * fy,
            A3 * x[5] + B2 * (u[0] + u[1] + u[2]),
        ]
    )


class NumpyAsmc:
    """The ASMC-RBF controller with numpy arrays."""

    def __init__(self) -> None:
        self.w = np.full((3, 5), 0.5)
        self.w_prev = self.w.copy()

    def __call__(self, t: float, x: np.ndarray, period: float) -> Tuple[np.ndarray, np.ndarray]:
        pd, vd, ad = reference(t)
        e = x[:3] - pd
        de = x[3:] - vd
        s = de + LAM * e
        inputs = np.stack([e, de, pd, vd, ad], axis=1)  # (3 nets, 5 inputs)
        h = np.exp(-((inputs[:, :, None] - CENTERS[None, None, :]) ** 2).sum(axis=1) / 2.0)  # (3, 5)
        g = np.array([s[0] * x[3] + s[1] * x[4], x[5] * (s[1] * x[3] - s[0] * x[4]), s[2] * x[5]])
        new = self.w + MU * period * h * g[:, None] + ALPHA * (self.w - self.w_prev)
        self.w_prev, self.w = self.w, new
        f = (new * h).sum(axis=1)
        a_hat_v = np.array([f[0] * x[3] - f[1] * x[5] * x[4], f[1] * x[5] * x[3] + f[0] * x[4], f[2] * x[5]])
        v = ad - LAM * de - a_hat_v - ETA * np.sign(s)
        sn, cs = math.sin(x[2]), math.cos(x[2])
        rt = np.array([[cs, sn, 0.0], [-sn, cs, 0.0], [0.0, 0.0, 1.0]])
        return BB_INV @ (rt @ v), e


def x0() -> np.ndarray:
    return np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0])


def run_numpy(t_end: float, dt: float) -> np.ndarray:
    n = int(round(t_end / dt))
    ctrl = NumpyAsmc()
    x = x0()
    out = np.empty((n + 1, 6))
    out[0] = x
    for k in range(n):
        t = k * dt
        u, _ = ctrl(t, x, dt)
        k1 = plant(x, u)
        k2 = plant(x + 0.5 * dt * k1, u)
        k3 = plant(x + 0.5 * dt * k2, u)
        k4 = plant(x + dt * k3, u)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[k + 1] = x
    return out


def run_solve_ivp_zoh(t_end: float, dt: float) -> Tuple[np.ndarray, Dict[str, int]]:
    from scipy.integrate import solve_ivp

    n = int(round(t_end / dt))
    ctrl = NumpyAsmc()
    x = x0()
    out = np.empty((n + 1, 6))
    out[0] = x
    nfev = 0
    for k in range(n):
        t = k * dt
        u, _ = ctrl(t, x, dt)
        sol = solve_ivp(lambda _t, y, u=u: plant(y, u), (t, t + dt), x, method="RK45", rtol=1e-8, atol=1e-10)
        nfev += sol.nfev
        x = sol.y[:, -1]
        out[k + 1] = x
    return out, {"steps": n, "evaluations": nfev}


def run_solve_ivp_rhs(t_end: float, dt: float) -> Tuple[np.ndarray, Dict[str, int]]:
    """The controller evaluated inside the right-hand side (no hold): what many users write.
    Adaptation uses the solver's own evaluation spacing, so it is not the same controller."""
    from scipy.integrate import solve_ivp

    ctrl = NumpyAsmc()
    last = [0.0]

    def rhs(t: float, x: np.ndarray) -> np.ndarray:
        period = max(t - last[0], 0.0)
        last[0] = t
        u, _ = ctrl(t, x, period)
        return plant(x, u)

    t_eval = np.arange(int(round(t_end / dt)) + 1) * dt
    sol = solve_ivp(rhs, (0.0, t_end), x0(), method="RK45", rtol=1e-6, atol=1e-9, t_eval=t_eval)
    return sol.y.T, {"steps": int(sol.t.size), "evaluations": int(sol.nfev), "status": int(sol.status)}


def run_control(t_end: float, dt: float) -> np.ndarray:
    """python-control: the sampled-data loop as one discrete-time nonlinear I/O system whose
    update is one RK4 step of the plant under the held controller output."""
    import control as ct

    ctrl = NumpyAsmc()
    n = int(round(t_end / dt))

    def update(t: float, x: np.ndarray, u_in: np.ndarray, params: dict) -> np.ndarray:
        u, _ = ctrl(t, x, dt)
        k1 = plant(x, u)
        k2 = plant(x + 0.5 * dt * k1, u)
        k3 = plant(x + 0.5 * dt * k2, u)
        k4 = plant(x + dt * k3, u)
        return x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)

    sys_ = ct.nlsys(update, lambda t, x, u, p: x, states=6, inputs=1, outputs=6, dt=dt)
    T = np.arange(n + 1) * dt
    resp = ct.input_output_response(sys_, T, np.zeros(n + 1), x0())
    return np.asarray(resp.states).T


def numba_runners() -> Tuple[Callable[[float, float], np.ndarray], Callable[..., np.ndarray]]:
    """The loop in numba: one run keeping every state, and a Monte Carlo over runs in ``prange``
    (each run its own plant coefficients and constant disturbance; the steady-state error
    ``max(|e_x|, |e_y|)`` over ``t >= 2`` s kept)."""
    from numba import njit, prange

    bb = BB_INV.copy()
    lam, eta, centers = LAM.copy(), ETA.copy(), CENTERS.copy()

    @njit(cache=False, fastmath=False)
    def deriv(x, u, c, d, out):  # type: ignore[no-untyped-def]
        a1, a2, a3, b1, b2 = c[0], c[1], c[2], c[3], c[4]
        s, co = math.sin(x[2]), math.cos(x[2])
        fx = -b1 * (u[0] + u[1] - 2 * u[2])
        fy = S3 * b1 * (u[0] - u[1])
        out[0], out[1], out[2] = x[3], x[4], x[5]
        out[3] = a1 * x[3] - a2 * x[5] * x[4] + co * fx - s * fy + d[0]
        out[4] = a1 * x[4] + a2 * x[5] * x[3] + s * fx + co * fy + d[1]
        out[5] = a3 * x[5] + b2 * (u[0] + u[1] + u[2]) + d[2]

    @njit(cache=False)
    def simulate(t_end, dt, c, d, ss_from, out):  # type: ignore[no-untyped-def]
        """One run with plant coefficients c and constant disturbance d: the states go into
        out (when it has rows); returns max(|e_x|, |e_y|) over t >= ss_from."""
        n = int(round(t_end / dt))
        keep = out.shape[0] > 0
        x = np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0])
        w = np.full((3, 5), 0.5)
        wp = w.copy()
        h = np.empty((3, 5))
        inp = np.empty(5)
        e, de, s, v, u, f = np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty(3)
        k1, k2, k3, k4, tmp = np.empty(6), np.empty(6), np.empty(6), np.empty(6), np.empty(6)
        worst = 0.0
        if keep:
            out[0] = x
        for k in range(n):
            t = k * dt
            sw, cw = math.sin(W0 * t), math.cos(W0 * t)
            pd = (R0 * cw, R0 * sw, YAW * t)
            vd = (-R0 * W0 * sw, R0 * W0 * cw, YAW)
            ad = (-R0 * W0 * W0 * cw, -R0 * W0 * W0 * sw, 0.0)
            for i in range(3):
                e[i] = x[i] - pd[i]
                de[i] = x[3 + i] - vd[i]
                s[i] = de[i] + lam[i] * e[i]
            if t >= ss_from:
                worst = max(worst, abs(e[0]), abs(e[1]))
            g = (s[0] * x[3] + s[1] * x[4], x[5] * (s[1] * x[3] - s[0] * x[4]), s[2] * x[5])
            for i in range(3):
                inp[0], inp[1], inp[2], inp[3], inp[4] = e[i], de[i], pd[i], vd[i], ad[i]
                acc = 0.0
                for j in range(5):
                    d2 = 0.0
                    for q in range(5):
                        d2 += (inp[q] - centers[j]) ** 2
                    h[i, j] = math.exp(-d2 / 2.0)
                    nw = w[i, j] + MU * dt * h[i, j] * g[i] + ALPHA * (w[i, j] - wp[i, j])
                    wp[i, j] = w[i, j]
                    w[i, j] = nw
                    acc += nw * h[i, j]
                f[i] = acc
            ahv = (f[0] * x[3] - f[1] * x[5] * x[4], f[1] * x[5] * x[3] + f[0] * x[4], f[2] * x[5])
            for i in range(3):
                sg = 1.0 if s[i] > 0 else (-1.0 if s[i] < 0 else 0.0)
                v[i] = ad[i] - lam[i] * de[i] - ahv[i] - eta[i] * sg
            sn, cs = math.sin(x[2]), math.cos(x[2])
            r0, r1, r2 = cs * v[0] + sn * v[1], -sn * v[0] + cs * v[1], v[2]
            for i in range(3):
                u[i] = bb[i, 0] * r0 + bb[i, 1] * r1 + bb[i, 2] * r2
            deriv(x, u, c, d, k1)
            for i in range(6):
                tmp[i] = x[i] + 0.5 * dt * k1[i]
            deriv(tmp, u, c, d, k2)
            for i in range(6):
                tmp[i] = x[i] + 0.5 * dt * k2[i]
            deriv(tmp, u, c, d, k3)
            for i in range(6):
                tmp[i] = x[i] + dt * k3[i]
            deriv(tmp, u, c, d, k4)
            for i in range(6):
                x[i] = x[i] + dt / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i])
            if keep:
                out[k + 1] = x
        return worst

    nominal = np.array([A1, A2, A3, B1, B2])

    @njit(cache=False)
    def run(t_end, dt):  # type: ignore[no-untyped-def]
        out = np.empty((int(round(t_end / dt)) + 1, 6))
        simulate(t_end, dt, nominal, np.zeros(3), 0.0, out)
        return out

    @njit(cache=False, parallel=True)
    def monte_carlo(coeffs, dist, t_end, dt, ss_from):  # type: ignore[no-untyped-def]
        ss = np.zeros(coeffs.shape[0])
        for r in prange(coeffs.shape[0]):
            ss[r] = simulate(t_end, dt, coeffs[r], dist[r], ss_from, np.empty((0, 6)))
        return ss

    return run, monte_carlo


def monte_carlo_rows(
    n: int, t_end: float, threads: int, rounds: int, add: Callable[..., None], nb_mc: object
) -> Dict[str, float]:
    """``n`` paper runs with the true plant's mass, friction and inertia ±30 % and a constant
    disturbance up to 0.5 m/s² (steady state from ``t_end / 2``): the runs one by one
    (``simulate_metrics`` in a loop), omnismc's Monte Carlo on ``threads`` threads (one run after
    another as before lanes, and in lanes exact and fast) and numba's ``prange``, interleaved for
    ``rounds`` rounds. Returns each one's paired ratio to the runs one by one, and the largest
    steady-state error difference between numba's runs and omnismc's."""
    base = omnismc.paper_scenario("asmc_rbf", t_end=t_end, metrics={"steady_state_from": t_end / 2})
    perturb = {"mass": 0.3, "wheel_friction": 0.3, "body_inertia": 0.3, "disturbance": 0.5}
    steps = n * int(round(t_end / 1e-4))
    from omnismc.montecarlo import _sample

    build = _sample(base, n, perturb, 0)[0]
    scenarios = [build(j) for j in range(n)]

    def mc(precision: str) -> Callable[[], object]:
        return lambda: omnismc.monte_carlo(
            base, n, perturb=perturb, threads=threads, precision=precision, progress=False
        )

    one = f"Monte Carlo {n} runs: simulate_metrics one by one"
    fns: Dict[str, Callable[[], object]] = {one: lambda: [omnismc.simulate_metrics(s) for s in scenarios]}
    labels = {"one_by_one": "runs one after another (before lanes)", "exact": "lanes, exact", "fast": "lanes, fast"}
    for precision, label in labels.items():
        fns[f"Monte Carlo {n} runs: omnismc, {label}"] = mc(precision)
    exact = mc("exact")()
    ss_ours = exact.metrics["steady_state_error"]  # type: ignore[attr-defined]
    gap = math.nan
    ss_nb: object = None
    if nb_mc is not None:
        # The plants and offsets omnismc drew, as coefficients for numba.
        p0 = base.plant_params
        factors = exact.factors  # type: ignore[attr-defined]
        cs = [
            omnismc.RobotParams(**{**p0, **{k: p0[k] * factors[k][j] for k in factors}}).coefficients()
            for j in range(n)
        ]
        coeffs = np.array([[c["a1"], c["a2"], c["a3"], c["b1"], c["b2"]] for c in cs])
        dist = np.ascontiguousarray(exact.disturbance)  # type: ignore[attr-defined]
        nb_mc(coeffs[:2], dist[:2], 10 * 1e-4, 1e-4, 0.0)  # compile
        fns[f"Monte Carlo {n} runs: numba prange"] = lambda: nb_mc(coeffs, dist, t_end, 1e-4, t_end / 2)
        ss_nb = nb_mc(coeffs, dist, t_end, 1e-4, t_end / 2)
        gap = float(np.nanmax(np.abs(np.asarray(ss_nb) - ss_ours)))
    times = interleaved(fns, rounds)
    summary = {"monte_carlo_ss_error_gap_vs_numba_m": gap}
    for name, ts in times.items():
        t = statistics.median(ts)
        extra = {"runs_per_s": n / t} if name == one else {"threads": threads, "runs_per_s": n / t}
        add(name, t, steps, None, extra)
        summary[f"{name}: × one by one, paired rounds"] = paired(times, one, name)
    return summary


def interleaved(fns: Dict[str, Callable[[], object]], rounds: int) -> Dict[str, List[float]]:
    """Each function once a round, in a shuffled order, for ``rounds`` rounds: the machine's
    swings (a shared VM's can be 1.7x) hit every function alike. Returns each one's times."""
    rng = random.Random(0)
    times: Dict[str, List[float]] = {k: [] for k in fns}
    for _ in range(rounds):
        order = list(fns)
        rng.shuffle(order)
        for k in order:
            t0 = time.perf_counter()
            result = fns[k]()
            times[k].append(time.perf_counter() - t0)
            del result  # freed outside the timing
    return times


def paired(times: Dict[str, List[float]], a: str, b: str) -> float:
    """The median over rounds of a's time over b's in the same round."""
    return statistics.median(x / y for x, y in zip(times[a], times[b]))


def median_time(fn: Callable[[], object], repeat: int) -> Tuple[float, object]:
    times, result = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def main(argv: List[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--slow-t-end", type=float, default=1.0)
    ap.add_argument("--repeat", type=int, default=15, help="interleaved rounds of the fast single runs")
    ap.add_argument("--slow-repeat", type=int, default=3)
    ap.add_argument(
        "--rhs-t-end",
        type=float,
        default=0.005,
        help="horizon of solve_ivp with the controller in the RHS (sgn makes it crawl)",
    )
    ap.add_argument("--mc-runs", type=int, default=1000, help="runs of the Monte Carlo rows")
    ap.add_argument("--mc-t-end", type=float, default=1.0, help="horizon of each Monte Carlo run, s")
    ap.add_argument("--mc-repeat", type=int, default=3, help="interleaved rounds of the Monte Carlo rows")
    ap.add_argument("--json", default=str(Path(__file__).with_name("compare.json")))
    args = ap.parse_args(argv)
    dt = 1e-4
    steps = int(round(args.t_end / dt))
    slow_steps = int(round(args.slow_t_end / dt))
    rows: List[Dict[str, object]] = []

    sc = omnismc.paper_scenario("asmc_rbf", t_end=args.t_end, record_every=1)
    ref_states = omnismc.simulate(sc).state
    sc_default = omnismc.paper_scenario("asmc_rbf", t_end=args.t_end)
    sc_none = omnismc.paper_scenario("asmc_rbf", t_end=args.t_end, record_every=steps)
    sc_dec = omnismc.paper_scenario("asmc_rbf", t_end=args.t_end, record_every=100)
    singles: Dict[str, Callable[[], object]] = {
        "default": lambda: omnismc.simulate(sc_default),
        "full": lambda: omnismc.simulate(sc),
        "decimated": lambda: omnismc.simulate(sc_dec),
        "thin": lambda: omnismc.simulate(sc_none),
        "metrics": lambda: omnismc.simulate_metrics(sc_none),
    }
    nb_mc, nb_states, compile_s = None, None, math.nan
    try:
        run, nb_mc = numba_runners()
        t0 = time.perf_counter()
        run(10 * dt, dt)
        compile_s = time.perf_counter() - t0
        nb_states = run(args.t_end, dt)
        singles["numba"] = lambda: run(args.t_end, dt)
    except ImportError as e:
        print(f"numba skipped: {e}")
    single = interleaved(singles, args.repeat)
    med = {k: statistics.median(v) for k, v in single.items()}
    t_default, t_ours, t_dec, t_thin, t_summary = (med[k] for k in ("default", "full", "decimated", "thin", "metrics"))
    tiny = omnismc.paper_scenario("asmc_rbf", t_end=10 * dt, record_every=1)
    t_tiny, _ = median_time(lambda: omnismc.simulate(tiny), 2000)
    batch = [omnismc.paper_scenario("asmc_rbf", "noise", t_end=args.t_end / 4, seed=i) for i in range(32)]
    b1, b2 = [], []
    for _ in range(7):  # interleaved, so that machine noise hits both alike
        b1.append(median_time(lambda: omnismc.simulate_batch(batch, threads=1, trace=False), 1)[0])
        b2.append(median_time(lambda: omnismc.simulate_batch(batch, threads=2, trace=False), 1)[0])
    t_b1, t_b2 = statistics.median(b1), statistics.median(b2)

    def add(
        name: str, seconds: float, n: int, states: np.ndarray | None, extra: Dict[str, object] | None = None
    ) -> None:
        per_step = seconds / n
        err = None
        if states is not None:
            m = min(len(states), len(ref_states))
            err = float(np.abs(states[:m, :2] - ref_states[:m, :2]).max())
        cores = float((extra or {}).get("threads", 1))  # type: ignore[arg-type]
        rows.append(
            {
                "name": name,
                "seconds": seconds,
                "steps": n,
                "ns_per_step": per_step * 1e9,
                "steps_per_s_per_core": 1 / per_step / cores,
                "max_position_diff_vs_omnismc_m": err,
                **(extra or {}),
            }
        )

    def vs_default(k: str) -> Dict[str, object]:
        return {"paired_ratio_to_default": paired(single, k, "default")}

    add("omnismc (default: every 10th step kept)", t_default, steps, None, vs_default("default"))
    add("omnismc (full trace)", t_ours, steps, ref_states, vs_default("full"))
    add("omnismc (decimated 1/100)", t_dec, steps, None, vs_default("decimated"))
    add("omnismc (metrics only)", t_summary, steps, None, vs_default("metrics"))
    if nb_states is not None:
        add("numba @njit loop", med["numba"], steps, nb_states, {"compile_seconds": compile_s, **vs_default("numba")})

    t_np, npx = median_time(lambda: run_numpy(args.slow_t_end, dt), args.slow_repeat)
    add("numpy RK4 loop", t_np, slow_steps, npx)  # type: ignore[arg-type]
    try:
        t_ivp, (ivp, info) = median_time(lambda: run_solve_ivp_zoh(args.slow_t_end, dt), 1)  # type: ignore[misc]
        add("scipy solve_ivp per sample (ZOH)", t_ivp, slow_steps, ivp, info)
        rhs_steps = int(round(args.rhs_t_end / dt))
        t_rhs, (rhs, info2) = median_time(lambda: run_solve_ivp_rhs(args.rhs_t_end, dt), 1)  # type: ignore[misc]
        add("scipy solve_ivp, controller in RHS", t_rhs, rhs_steps, rhs, info2)
    except ImportError as e:
        print(f"scipy skipped: {e}")
    try:
        t_ct, ctx = median_time(lambda: run_control(args.slow_t_end, dt), 1)
        add("python-control input_output_response", t_ct, slow_steps, ctx)  # type: ignore[arg-type]
    except ImportError as e:
        print(f"python-control skipped: {e}")

    threads = os.cpu_count() or 1
    mc_summary = monte_carlo_rows(args.mc_runs, args.mc_t_end, threads, args.mc_repeat, add, nb_mc)
    by_name = {str(r["name"]): float(r["ns_per_step"]) for r in rows}  # type: ignore[arg-type]
    base = rows[0]["ns_per_step"]
    print(
        f"closed loop: ASMC-RBF, dt = {dt} s, controller every step; "
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {sys.version.split()[0]}\n"
    )
    print(
        f"{'implementation':<58} {'steps':>9} {'median s':>9} {'ns/step':>8} {'Msteps/s/core':>13} "
        f"{'× omnismc':>9} {'max |Δp| m':>10}"
    )
    for r in rows:
        # The interleaved single runs: the median of each round's ratio (robust to the machine's
        # swings); the others: the ratio of medians.
        ratio = float(r.get("paired_ratio_to_default", float(r["ns_per_step"]) / float(base)))  # type: ignore[arg-type]
        r["ratio_to_omnismc"] = ratio
        diff = r["max_position_diff_vs_omnismc_m"]
        print(
            f"{r['name']:<58} {r['steps']:>9} {float(r['seconds']):>9.4f} {float(r['ns_per_step']):>8.0f} "  # type: ignore[arg-type]
            f"{float(r['steps_per_s_per_core']) / 1e6:>13.2f} "  # type: ignore[arg-type]
            f"{ratio:>9.2f} {'—' if diff is None else f'{diff:.1e}':>10}"
        )
        extras = {k: v for k, v in r.items() if k in ("compile_seconds", "evaluations", "status", "threads")}
        if extras:
            print(f"{'':<58} {extras}")
    floor_ns = None
    est = Path(__file__).resolve().parents[1] / "target/criterion/transcendental_floor_per_step/new/estimates.json"
    if est.exists():
        floor_ns = json.loads(est.read_text())["median"]["point_estimate"]

    def t_min(k: str) -> float:
        return min(single[k])

    goals = [
        (
            "wheel / numba (goal <= 0.9), paired rounds",
            paired(single, "default", "numba") if nb_states is not None else math.nan,
        ),
        ("wheel / numba, fastest of each", t_min("default") / t_min("numba") if nb_states is not None else math.nan),
        ("numpy loop / wheel (goal >= 250)", by_name["numpy RK4 loop"] / base),
        ("faithful solve_ivp / wheel (goal >= 300)", by_name.get("scipy solve_ivp per sample (ZOH)", math.nan) / base),
        (
            "wheel per step / transcendental floor (goal <= 1.3)",
            by_name["omnismc (metrics only)"] / floor_ns if floor_ns else math.nan,
        ),
    ]
    summary = {
        "call_overhead_10_steps_us": t_tiny * 1e6,
        "decimated_recording_overhead": paired(single, "decimated", "metrics") - 1,
        "full_trace_overhead": paired(single, "full", "metrics") - 1,
        "default_trace_overhead": paired(single, "default", "metrics") - 1,
        "no_recording_run_s": t_thin,
        "batch16_1thread_s": t_b1,
        "batch16_2threads_s": t_b2,
        "batch_speedup_2_threads": t_b1 / t_b2,
        **mc_summary,
    }
    print()
    for k, v in summary.items():
        print(f"{k:<32} {v:.4g}")
    print()
    for k, v in goals:
        print(f"{k:<52} {v:.3g}")
    if floor_ns is None:
        print("(the floor comes from `cargo bench --bench core -- floor`; run it first to see that ratio)")
    summary.update({k: v for k, v in goals})
    Path(args.json).write_text(
        json.dumps(
            {
                "machine": {
                    "cpu": platform.processor() or platform.machine(),
                    "cores": os.cpu_count(),
                    "python": sys.version,
                },
                "rows": rows,
                "summary": summary,
            },
            indent=2,
        )
    )
    print(f"\nwritten {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
