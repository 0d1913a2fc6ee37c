#!/usr/bin/env python3
"""Sweeps one gain of the paper's figure scenario through the REST API and tabulates the runs.

Python standard library only (urllib). The scenario comes from the server itself
(GET /api/v1/examples/paper-fig), so the script runs from anywhere.

usage: examples/rest/sweep_gain.py [SERVER_URL] [--param gain|decay] [--values 0.5,1,2]
       (default http://127.0.0.1:8080, --param gain)
"""

import argparse
import copy
import json
import sys
import urllib.error
import urllib.request

# Where each sweepable parameter lives in the scenario format, and its default sweep.
PARAMS = {
    "gain": (("controller", "gain"), [0.5, 1.0, 2.0, 4.0]),
    "decay": (("funnel", "decay"), [0.35, 0.7, 1.4, 2.8]),
}


def call(url, body=None):
    """Returns (HTTP status, decoded JSON body); error statuses are answers too."""
    data = None if body is None else json.dumps(body).encode("utf-8")
    request = urllib.request.Request(url, data=data, method="GET" if body is None else "POST")
    if body is not None:
        request.add_header("Content-Type", "application/json")
    try:
        with urllib.request.urlopen(request, timeout=120) as response:
            return response.status, json.load(response)
    except urllib.error.HTTPError as error:  # 4xx/5xx: the body is a problem+json
        return error.code, json.load(error)


def number(value, digits=3):
    return "-" if value is None else f"{value:.{digits}g}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("url", nargs="?", default="http://127.0.0.1:8080")
    parser.add_argument("--param", choices=sorted(PARAMS), default="gain")
    parser.add_argument("--values", help="comma-separated values (default: a factor-2 sweep)")
    args = parser.parse_args()
    base = args.url.rstrip("/")
    (group, key), values = PARAMS[args.param]
    if args.values:
        values = [float(v) for v in args.values.split(",")]

    try:
        status, scenario = call(base + "/api/v1/examples/paper-fig")
    except urllib.error.URLError as error:
        sys.exit(f"cannot reach {base}: {error.reason} (start one with: funnelras serve)")
    if status != 200:
        sys.exit(f"GET /api/v1/examples/paper-fig -> {status}: {scenario.get('detail')}")

    print(f"{'params.' + group + '.' + key:>22} {'run':>3} {'status':>9} {'iterations':>10} "
          f"{'reach_time':>10} {'max_abs_input':>13}")
    failures = 0
    for value in values:
        trial = copy.deepcopy(scenario)
        trial.setdefault("params", {}).setdefault(group, {})[key] = value
        status, result = call(base + "/api/v1/synthesize", trial)
        if status != 200:
            failures += 1
            errors = "; ".join(f"{e['pointer']}: {e['message']}" for e in result.get("errors", []))
            print(f"{value:>22g}   - HTTP {status}: {errors or result.get('detail')}")
            continue
        for index, run in enumerate(result["runs"]):
            metrics = run["metrics"]
            print(f"{value:>22g} {index:>3} {run['status']:>9} {run['iterations']:>10} "
                  f"{number(metrics['reach_time']):>10} {number(metrics['max_abs_input']):>13}")
        for warning in result["warnings"]:
            print(f"{'':>22} warning: {warning}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
