#!/usr/bin/python3
"""Writes the lists in README.md that come from sinterdem's registries.

Each list is the fenced block that follows its marker line in README.md, and
holds what a sinterdem command prints (`sinterdem effects`, `sinterdem
probes`). With --check nothing is written: the exit status is 1 and each
stale list is named when a block differs from what the command prints now
(ctest runs this, so a new effect or probe without its README line fails).

  /usr/bin/python3 tools/readme_lists.py [--check] [--sinterdem BIN] [--readme FILE]
  /usr/bin/python3 tools/readme_lists.py --self-test --sinterdem BIN
"""
import argparse
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (the line before the block, the command's arguments)
LISTS = [
    ("`sinterdem effects` prints this list from the registry:", ["effects"]),
    ("`sinterdem probes` prints the probe types from the registry:", ["probes"]),
]


def block_span(text, marker, readme):
    """The [start, end) of the fenced block's body after the marker line."""
    at = text.find(marker + "\n")
    if at < 0:
        raise SystemExit(f"{readme}: no line \"{marker}\"")
    fence = text.find("```\n", at + len(marker))
    if fence < 0 or text[at + len(marker) + 1:fence].strip():
        raise SystemExit(f"{readme}: the line \"{marker}\" is not followed by a ``` block")
    start = fence + 4
    end = text.find("```\n", start)
    if end < 0:
        raise SystemExit(f"{readme}: the block after \"{marker}\" is not closed")
    return start, end


def listed(sinterdem, args):
    out = subprocess.run([sinterdem] + args, capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"{sinterdem} {' '.join(args)} failed: {out.stderr.strip()}")
    return out.stdout


def update(readme, sinterdem, check):
    with open(readme, encoding="utf-8") as f:
        text = f.read()
    stale = []
    for marker, args in LISTS:
        start, end = block_span(text, marker, readme)
        now = listed(sinterdem, args)
        if text[start:end] != now:
            stale.append("sinterdem " + " ".join(args))
            text = text[:start] + now + text[end:]
    if check:
        for name in stale:
            print(f"{readme}: the list of `{name}` is stale: "
                  f"run /usr/bin/python3 tools/readme_lists.py", file=sys.stderr)
        return 1 if stale else 0
    if stale:
        with open(readme + ".tmp", "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(readme + ".tmp", readme)
        print(f"{readme}: wrote the lists of " + ", ".join(f"`{n}`" for n in stale))
    return 0


def self_test(sinterdem):
    """The check passes on a README it has just written, and fails on one
    whose list lost a line."""
    with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as f:
        text = f.read()
    with tempfile.TemporaryDirectory() as tmp:
        copy = os.path.join(tmp, "README.md")
        with open(copy, "w", encoding="utf-8") as f:
            f.write(text)
        update(copy, sinterdem, check=False)
        if update(copy, sinterdem, check=True) != 0:
            print("self-test: the check fails on the README it wrote", file=sys.stderr)
            return 1
        with open(copy, encoding="utf-8") as f:
            written = f.read()
        start, end = block_span(written, LISTS[0][0], copy)
        body = written[start:end]
        cut = body[:body.index("\n") + 1] + body[body.index("\n", body.index("\n") + 1) + 1:]
        with open(copy, "w", encoding="utf-8") as f:
            f.write(written[:start] + cut + written[end:])
        if update(copy, sinterdem, check=True) != 1:
            print("self-test: the check passes a list with a line missing", file=sys.stderr)
            return 1
    print("self-test: the check passes the written lists and fails a stale one")
    return 0


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true", help="write nothing; exit 1 if a list is stale")
    p.add_argument("--sinterdem", default=os.path.join(ROOT, "build", "sinterdem"))
    p.add_argument("--readme", default=os.path.join(ROOT, "README.md"))
    p.add_argument("--self-test", action="store_true")
    a = p.parse_args()
    if a.self_test:
        return self_test(a.sinterdem)
    return update(a.readme, a.sinterdem, a.check)


if __name__ == "__main__":
    sys.exit(main())
