"""Overhead of a Python controller and a Python reference over the built-in ones, per call.

    python benches/user_code.py

Runs the paper's SMC for 2 s (20 000 control samples and steps) three ways in one process:
built-in, with a Python controller that returns a constant (the binding's cost alone), and
with a Python reference (called every step). Reports the best of 5 and the overhead per call.
"""

import time

import omnismc

SC = omnismc.paper_scenario("smc", t_end=2.0)
CALLS = round(SC.t_end / SC.dt)


def best(fn, repeat=5):  # type: ignore[no-untyped-def]
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def zero(t, state, reference):  # type: ignore[no-untyped-def]
    return (0.0, 0.0, 0.0)


def still(t):  # type: ignore[no-untyped-def]
    return ((0.3, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def main() -> None:
    builtin = best(lambda: omnismc.simulate_metrics(SC))
    controller = best(lambda: omnismc.simulate_metrics(SC, controller=zero))
    reference = best(lambda: omnismc.simulate_metrics(SC, reference=still))
    print(f"built-in run: {builtin * 1e3:.1f} ms ({builtin / CALLS * 1e9:.0f} ns a step)")
    print(f"Python controller: +{(controller - builtin) / CALLS * 1e6:.2f} µs a call")
    print(f"Python reference: +{(reference - builtin) / CALLS * 1e6:.2f} µs a call")


if __name__ == "__main__":
    main()
