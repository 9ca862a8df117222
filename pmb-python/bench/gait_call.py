"""What one `pmb.gait` call costs from Python against the same gait called in Rust, timed in
the same process and minute (the machine's load moves both alike).

    python pmb-python/bench/gait_call.py [--number 1000] [--repeat 7]

For `default`, pmb.gait("tuned-quartic") (the SLIP periodic attack angle, the verified gait
and its series, the JSON fields as attributes), and `theta0`, the same with theta0_deg given,
it prints the best of `repeat` runs of `number` calls in microseconds per call:
  python   the Python call (timeit);
  embed    its Rust side alone, timed in Rust: pmb::cli::embed::gait (the CLI's argument
           checks, the gait, the JSON value), no Python;
  library  the bare library call timed in Rust: the SLIP angle where needed, then
           pmb_gait::<TunedQuartic> on a reused workspace;
and the ratios python / library and python / embed.
"""

from __future__ import annotations

import argparse
import timeit

import pmb
from pmb import _pmb

THETA0_DEG = 17.829747009838417  # the SLIP periodic angle at 3 / -0.5 m/s


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--number", type=int, default=1000, help="calls per timing run")
    parser.add_argument("--repeat", type=int, default=7, help="runs (the best is kept)")
    args = parser.parse_args()
    for name, theta0 in (("default", None), ("theta0", THETA0_DEG)):
        call = lambda: pmb.gait("tuned-quartic", theta0_deg=theta0)  # noqa: E731
        call()  # warm: the thread's workspace
        best = {"python": float("inf"), "embed": float("inf"), "library": float("inf")}
        for _ in range(args.repeat):  # interleaved, so a load spike hits all three
            t = timeit.timeit(call, number=args.number)
            best["python"] = min(best["python"], 1e6 * t / args.number)
            best["embed"] = min(best["embed"], _pmb._rust_gait_us(args.number, theta0_deg=theta0))
            best["library"] = min(
                best["library"], _pmb._rust_gait_us(args.number, theta0_deg=theta0, library=True)
            )
        print(
            f"{name:<8} python {best['python']:8.2f} us, embed {best['embed']:8.2f} us, "
            f"library {best['library']:8.2f} us per call; python/library "
            f"{best['python'] / best['library']:.3f}, python/embed {best['python'] / best['embed']:.3f}"
        )


if __name__ == "__main__":
    main()
