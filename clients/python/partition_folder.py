#!/usr/bin/env python3
"""Example: partition every layer file in a folder through medialpartd and
print z, robots and imbalance per layer.

    python3 clients/python/partition_folder.py examples --host 127.0.0.1 --port 7878
"""
import argparse
import glob
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from medialpart_client import Client, MedialpartError, load_layer  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder")
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=7878)
    ap.add_argument("--http", help="use HTTP at this base URL instead of TCP")
    ap.add_argument("--alpha", type=float, default=0.2)
    ap.add_argument("--generations", type=int, default=200)
    args = ap.parse_args()
    files = sorted(glob.glob(os.path.join(args.folder, "*.json")))
    if not files:
        sys.exit("no *.json layer files in %s" % args.folder)
    client = Client.http(args.http) if args.http else Client.tcp(args.host, args.port)
    with client:
        results = client.partition_part([load_layer(f) for f in files], alpha=args.alpha,
                                        generations=args.generations)
    print("%-28s %8s %6s %9s" % ("layer", "z", "robots", "max/min"))
    failed = 0
    for f, r in zip(files, results):
        name = os.path.basename(f)
        if isinstance(r, MedialpartError):
            failed += 1
            print("%-28s %s" % (name, r))
        else:
            z = r["layer"]["z"]
            print("%-28s %8s %6d %9.4f" % (name, "-" if z is None else "%g" % z, r["robots"],
                                          r["imbalance"]["max_over_min"]))
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
