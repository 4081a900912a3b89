"""The ``skwrinkle`` command."""
from __future__ import annotations

import argparse
import sys


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="skwrinkle", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("demo", help="run the corner-loaded membrane demo")
    args = parser.parse_args(argv)
    if args.command == "demo":
        print("skwrinkle demo: not yet available")
    return 0


if __name__ == "__main__":
    sys.exit(main())
