"""``aeroflex cache``."""

from __future__ import annotations

import argparse

from .options import FLAGS, print_json


def run(args: argparse.Namespace) -> None:
    from ..aero.cache import cache_usage, clear_cache

    usage = clear_cache() if args.clear else cache_usage()
    data = usage.to_dict() | {"cleared": bool(args.clear)}
    if args.json:
        print_json(data)
        return
    held = f"{data['entries']} pressure matrices, {data['size'] / 2**20:.1f} MB of a {data['limit'] / 2**20:.0f} MB bound"
    if args.clear:
        print(f"cleared {data['folder']}: it held {held}")
    else:
        print(
            f"{data['folder']}: {held} (AEROFLEX_CACHE, AEROFLEX_CACHE_LIMIT_MB; least recently used evicted first)"
        )


def add_parser(sub) -> None:
    """The subcommand's parser."""
    p = sub.add_parser(
        "cache", help="the doublet lattice's disk cache: where it is, what it holds; --clear empties it"
    )
    p.add_argument("--clear", action="store_true", help="remove every cached pressure matrix")
    p.add_argument("--json", **FLAGS["json"])
    p.set_defaults(run=run, command="cache", parser=p)
