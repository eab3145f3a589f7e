"""Path data (`d`) into its commands and their numbers, before any geometry.

Input: the attribute string. Output: `scan_path(d, errors)` -> an iterable of (command, args):
the command letter as written (an implicit repetition after a moveto is the lineto it stands
for, "L" or "l"), and a list of exactly as many floats as the command takes (arc flags as 0.0
or 1.0). It stops at the first error (a bad command, bad or non-finite arguments, data not
beginning with a moveto) and then appends one message to `errors`: SVG's error rule keeps
every command before it. `frontend.svg.pathdata.parse_path` draws the commands.

Two readers give the same commands. `_plain_commands` reads the form nearly every file writes
(numbers apart by whitespace and/or one comma, commands between them, no arcs) with string
methods: two searches check the characters and the commas, one split cuts it at the command
letters, and str.split (commas made spaces) and float() read each command's numbers. Anything else, or anything that would be
an error, returns None and `_scan` reads it one token at a time with the grammar's regexes
(arc flags may be packed as "0110", errors need their offsets). The split finds the same
numbers as the token reader where it accepts the text: with the characters limited to
digits, signs, points and e/E, float() accepts exactly the strings the grammar's number
matches, and a token that the grammar would split into two numbers (as "1-2") is no float
and sends the text to the token reader. A comma is valid between numbers and after a
number before a command, once: just where the token reader skips one.
"""
from __future__ import annotations

import math
import re

from .units import NUMBER

_NUM = re.compile(r"[ \t\r\n]*(%s)[ \t\r\n]*,?[ \t\r\n]*" % NUMBER)
_FLAG = re.compile(r"[ \t\r\n]*([01])[ \t\r\n]*,?[ \t\r\n]*")
_CMD = re.compile(r"[ \t\r\n]*([MmZzLlHhVvCcSsQqTtAa])[ \t\r\n]*")
_TAIL = re.compile(r"[ \t\r\n]*\Z")
_ARGS = {"m": "nn", "l": "nn", "h": "n", "v": "n", "c": "nnnnnn", "s": "nnnn",
         "q": "nnnn", "t": "nn", "a": "nnnffnn", "z": ""}
_ARITY = {c: len(kinds) for c, kinds in _ARGS.items()}
_IMPLICIT = {"M": "L", "m": "l"}   # coordinates after a moveto's are linetos

_LETTERS = "MmZzLlHhVvCcSsQqTt"   # no arcs: their flags may be packed ("0110")
_NOT_PLAIN = re.compile(r"[^0-9.eE+\-, \t\r\n%s]" % _LETTERS)
_BAD_COMMA = re.compile(r"(?:\A|[,%s])[ \t\r\n]*," % _LETTERS)
_COMMAND_SPLIT = re.compile("([%s])" % _LETTERS)


def _plain_commands(d: str) -> list[tuple[str, list[float]]] | None:
    """The commands of error-free, arc-free path data in the plain form; None otherwise."""
    if _NOT_PLAIN.search(d) or _BAD_COMMA.search(d):
        return None
    chunks = _COMMAND_SPLIT.split(d.replace(",", " "))   # text, command, text, command, ...
    if chunks[0].strip() or len(chunks) > 1 and chunks[1] not in "Mm":
        return None   # a number before the first command, or no moveto first: an error
    out = []
    total = 0.0
    for i in range(1, len(chunks), 2):
        cmd = chunks[i]
        try:   # a token that is not one whole number ("1-2", "1e"): the token reader splits it
            values = list(map(float, chunks[i + 1].split()))
        except ValueError:
            return None
        total += sum(values)
        k = _ARITY[cmd.lower()]
        if k == 0:
            if values:
                return None   # numbers after a closepath
            out.append((cmd, values))
            continue
        if len(values) == k:   # the common case: one command, its own numbers
            out.append((cmd, values))
            continue
        if not values or len(values) % k:
            return None
        out.append((cmd, values[:k]))
        if len(values) > k:
            again = _IMPLICIT.get(cmd, cmd)
            out.extend((again, values[j:j + k]) for j in range(k, len(values), k))
    # a sum past 1.8e308 may be of finite numbers too: the token reader then decides
    return out if math.isfinite(total) else None


def _scan(d: str, errors: list[str]):
    """The commands of any path data, read one token at a time; stops at the first error."""
    pos = 0
    cmd = None
    first = True
    while True:
        m = _CMD.match(d, pos)
        if m:
            cmd = m.group(1)
            pos = m.end()
        elif _TAIL.match(d, pos):
            return
        elif cmd is None or cmd in "zZ":
            errors.append("path data: expected a command at offset %d" % pos)
            return
        else:
            cmd = _IMPLICIT.get(cmd, cmd)
        if first and cmd not in "Mm":
            errors.append("path data must begin with a moveto")
            return
        first = False
        kinds = _ARGS[cmd.lower()]
        args = []
        for kind in kinds:
            am = (_NUM if kind == "n" else _FLAG).match(d, pos)
            if not am:
                break
            v = float(am.group(1))
            if not math.isfinite(v):
                break
            args.append(v)
            pos = am.end()
        if len(args) != len(kinds):
            errors.append("path data: bad arguments for '%s' at offset %d" % (cmd, pos))
            return
        yield cmd, args


def scan_path(d: str, errors: list[str]):
    plain = _plain_commands(d)
    return plain if plain is not None else _scan(d, errors)
