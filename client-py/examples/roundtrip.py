"""Round-trip latency from Python: set_goal to the solution answering it, printed as JSON.
``python client-py/examples/roundtrip.py <instance> [count]``."""

import json
import math
import sys
import time

import collisionik


def main(instance: str, count: int) -> None:
    times = []
    with collisionik.Client(instance) as c:
        for k in range(count + 100):
            x = 0.02 * math.sin(k * 0.01)
            t0 = time.perf_counter()
            seq = c.set_goal([x, 0.0, 0.0], relative=True)
            c.wait_for_goal(seq, timeout=1.0)
            if k >= 100:
                times.append((time.perf_counter() - t0) * 1e6)
    times.sort()
    at = lambda p: times[round((len(times) - 1) * p)]  # noqa: E731
    print(json.dumps({"client": "python", "instance": instance, "round_trips": len(times), "p50_us": round(at(0.5), 1), "p99_us": round(at(0.99), 1), "max_us": round(times[-1], 1)}))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "ur5", int(sys.argv[2]) if len(sys.argv) > 2 else 2000)
