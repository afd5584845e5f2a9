import json
import math
import sys


def multiply(q, p):
    w1, x1, y1, z1 = q
    w2, x2, y2, z2 = p
    return [
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    ]


def log(q):
    w, x, y, z = q
    s = math.sqrt(x * x + y * y + z * z)
    n = math.sqrt(w * w + s * s)
    k = math.acos(w / n) / s if s > 1e-8 else 0.0  # a typical small-angle cut-off
    return [math.log(n), k * x, k * y, k * z]


for line in sys.stdin:
    req = json.loads(line)
    x = {k: ([float(c) for c in v] if isinstance(v, list) else float(v)) for k, v in req["inputs"].items()}
    try:
        if req["op"] == "multiply":
            reply = {"outputs": {"out": multiply(x["q"], x["p"])}}
        elif req["op"] == "log":
            reply = {"outputs": {"out": log(x["q"])}}
        else:
            reply = {"not_provided": True}
    except (ValueError, ZeroDivisionError, OverflowError) as exc:
        reply = {"error": str(exc)}
    print(json.dumps(reply), flush=True)
