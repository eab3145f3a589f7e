"""Path data grammar, SVG's error rule, arcs, point lists on huge inputs, and a fuzz test."""
import math

import numpy as np
from hypothesis import given, settings, strategies as st

from frontend.scene import PathData, Verb
from frontend.svg import pathdata, pathscan
from frontend.svg.pathdata import parse_path, parse_points

M, L, Q, C, Z = Verb.MOVE, Verb.LINE, Verb.QUAD, Verb.CUBIC, Verb.CLOSE


def verbs(p):
    return [int(v) for v in p.verbs]


def test_absolute_and_relative_lines():
    p, err = parse_path("M10 10 L20 10 l0 10 H5 h5 V0 v5 z")
    assert err is None
    assert verbs(p) == [M, L, L, L, L, L, L, Z]
    assert p.points.tolist() == [[10, 10], [20, 10], [20, 20], [5, 20], [10, 20], [10, 0],
                                 [10, 5]]


def test_implicit_commands_after_moveto():
    p, _ = parse_path("M 10 10 20 20 30 10")
    assert verbs(p) == [M, L, L]
    p, _ = parse_path("m 10 10 20 20 10 -10")
    assert p.points.tolist() == [[10, 10], [30, 30], [40, 20]]
    p, _ = parse_path("M10 10 H 20 30")
    assert p.points.tolist() == [[10, 10], [20, 10], [30, 10]]


def test_compact_numbers():
    p, err = parse_path("M1.5.5L-1-2l1e1,2E-1")
    assert err is None
    assert p.points.tolist() == [[1.5, 0.5], [-1, -2], [9, -1.8]]


def test_smooth_curves_reflect_control_points():
    p, _ = parse_path("M0 0 C 10 0 20 10 20 20 S 30 40 40 40")
    assert verbs(p) == [M, C, C]
    assert p.points[4].tolist() == [20, 30]     # reflection of (20, 10) about (20, 20)
    p, _ = parse_path("M0 0 Q 10 0 20 20 T 40 40")
    assert verbs(p) == [M, Q, Q] and p.points[3].tolist() == [30, 40]
    p, _ = parse_path("M0 0 L 5 5 S 30 40 40 40")   # S after L: first control = current point
    assert p.points[2].tolist() == [5, 5]
    p, _ = parse_path("M0 0 T 10 10")
    assert p.points[1].tolist() == [0, 0]


def test_close_then_draw_starts_at_subpath_start():
    p, _ = parse_path("M10 10 L20 10 Z L 30 30 z m 5 5 l 1 1")
    assert verbs(p) == [M, L, Z, M, L, Z, M, L]
    assert p.points[2].tolist() == [10, 10] and p.points[4].tolist() == [15, 15]


def test_error_rule_keeps_the_prefix():
    p, err = parse_path("M 10 10 L 20 20 L 30 x L 40 40")
    assert err is not None and verbs(p) == [M, L]
    p, err = parse_path("L 10 10")
    assert err is not None and p.is_empty()
    p, err = parse_path("M 10 10 L 20")
    assert err is not None and p.is_empty()       # a lone moveto draws nothing
    p, err = parse_path("M 10 10 L 20 20 #")
    assert err is not None and verbs(p) == [M, L]


def test_trailing_and_repeated_movetos():
    p, _ = parse_path("M 10 10 M 20 20 L 30 30 M 40 40")
    assert verbs(p) == [M, L] and p.points[0].tolist() == [20, 20]
    assert parse_path("")[0].is_empty() and parse_path("   ")[1] is None


def test_arc_flags_without_separators():
    p, err = parse_path("M0 0 a1 1 0 00.5.5")
    assert err is None and verbs(p)[0] == M and all(v == C for v in verbs(p)[1:])
    assert p.points[-1].tolist() == [0.5, 0.5]
    p2, err2 = parse_path("M 100 100 h 25 a 25 25 0 1 1-25 -25 z")
    assert err2 is None and p2.points[-1].tolist() == [100, 75]
    _, err3 = parse_path("M 0 0 a 25 25 0 1 2 25 -25")
    assert err3 is not None
    _, err4 = parse_path("M 0 0 a 25 25 0 -1 0 25 -25")
    assert err4 is not None


def test_arc_is_on_the_circle_and_split_in_quarters():
    p, _ = parse_path("M 0 0 A 10 10 0 1 1 0 20")   # half circle around (0, 10), sweep
    assert verbs(p) == [M, C, C]
    ends = p.points[[3, 6]]
    assert np.allclose(np.hypot(ends[:, 0], ends[:, 1] - 10), 10)
    # the midpoint of the first cubic lies on the circle too (error of a 90-degree cubic)
    p0, c1, c2, p1 = p.points[0:4]
    mid = (p0 + 3 * c1 + 3 * c2 + p1) / 8
    assert abs(math.hypot(mid[0], mid[1] - 10) - 10) < 0.003


def test_arc_radii_scaled_up_and_zero_radius():
    p, _ = parse_path("M 0 0 A 1 1 0 0 1 20 0")    # radii too small: half circle of r=10
    ys = p.points[:, 1]
    assert abs(ys.min() + 10) < 1e-6 or abs(ys.max() - 10) < 1e-6
    p, _ = parse_path("M 0 0 A 0 5 0 0 1 20 0")
    assert verbs(p) == [M, L]
    p, _ = parse_path("M 0 0 A 5 5 0 0 1 0 0")     # same endpoints: nothing
    assert p.is_empty()


def test_points():
    pts, err = parse_points("10,20 30,40")
    assert err is None and pts.tolist() == [[10, 20], [30, 40]]
    pts, err = parse_points("10 20 30")
    assert err is not None and pts.tolist() == [[10, 20]]
    pts, err = parse_points("10 20 30 40 x 50 60")
    assert err is not None and pts.tolist() == [[10, 20], [30, 40]]
    pts, err = parse_points("1-2-3.5.5")
    assert pts.tolist() == [[1, -2], [-3.5, 0.5]]
    pts, err = parse_points("1 2 1e999 4")
    assert err is not None and pts.tolist() == [[1, 2]]


def test_points_whose_sum_overflows_are_still_finite():
    pts, err = parse_points("1e308 1.5e308 1e308 1e308")
    assert err is None and pts.tolist() == [[1e308, 1.5e308], [1e308, 1e308]]


_NUMBER_TEXT = st.builds("{}{}{}".format, st.sampled_from(["", "-", "+"]),
                         st.from_regex(r"\A(\d{1,12}(\.\d{0,12})?|\.\d{1,12})\Z"),
                         st.sampled_from(["", "e5", "E-7", "e308", "e-320", "e400"]))


@settings(max_examples=200, deadline=None)
@given(st.lists(_NUMBER_TEXT, min_size=2, max_size=12).filter(lambda n: len(n) % 2 == 0))
def test_points_are_the_doubles_numpy_reads(numbers):
    pts, err = parse_points(" ".join(numbers))
    want = np.array(numbers, np.float64)   # numpy's own string conversion
    finite = np.isfinite(want)
    keep = len(want) if finite.all() else int(np.argmax(~finite)) // 2 * 2
    assert (err is None) == bool(finite.all())
    assert np.array_equal(pts.ravel(), want[:keep])


def test_huge_polygon_reads_every_point():
    # its speed is bench/test_bench_parse.py's to measure
    rng = np.random.default_rng(1)
    want = np.round(rng.uniform(0, 1000, (200_000, 2)), 3)
    pts, err = parse_points(" ".join("%.3f,%.3f" % tuple(p) for p in want))
    assert err is None and np.array_equal(pts, want)


def test_long_path_reads_every_segment():
    d = "M0 0 " + " ".join("L%d %d" % (i, i % 7) for i in range(50_000))
    p, err = parse_path(d)
    assert err is None and verbs(p) == [M] + [L] * 50_000
    assert np.array_equal(p.points, [[0, 0]] + [[i, i % 7] for i in range(50_000)])


PATH_ALPHABET = "MmLlHhVvCcSsQqTtAaZz0123456789.,-+eE \n"


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet=PATH_ALPHABET, max_size=80) | st.text(max_size=40))
def test_fuzz_path(d):
    p, err = parse_path(d)
    assert isinstance(p, PathData) and (err is None or isinstance(err, str))
    assert p.points.shape[1] == 2 and p.points.dtype == np.float64
    n = sum({M: 1, L: 1, Q: 2, C: 3, Z: 0}[int(v)] for v in p.verbs)
    assert n == len(p.points)
    assert len(p.verbs) == 0 or p.verbs[0] == M
    assert np.isfinite(p.points).all()


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet="0123456789.,-+eE \tx", max_size=60))
def test_fuzz_points(text):
    pts, err = parse_points(text)
    assert pts.ndim == 2 and pts.shape[1] == 2 and (err is None or isinstance(err, str))


def test_overflow_to_infinity_is_an_error():
    p, err = parse_path("M 0 0 L 10 10 m 1e308 0 l 1e308 0 L 5 5")
    assert err is not None and np.isfinite(p.points).all()
    assert verbs(p) == [M, L]


PLAIN_PIECES = ["M", "m", "L", "l", "H", "h", "V", "v", "C", "c", "S", "s", "Q", "q", "T", "t",
                "Z", "z", "A", "1", "-2.5", ".5", "3.", "1e3", "-1E-2", "1e400", "1-2", "1.5.5",
                " ", ",", ", ", " , ", "\n", "\t", ",,", "e", "+", "x"]


@settings(max_examples=400, deadline=None)
@given(st.lists(st.sampled_from(PLAIN_PIECES), max_size=30).map("".join))
def test_plain_reader_gives_the_token_readers_commands(d):
    """The string-method reader accepts only text the token reader reads without an error,
    and reads the same commands and numbers from it."""
    plain = pathscan._plain_commands(d)
    errors = []
    tokens = list(pathscan._scan(d, errors))
    if plain is not None:
        assert errors == [] and plain == tokens


def test_plain_reader_reads_the_common_forms():
    for d in ("M10 10 L20 10 l0 10 H5 h5 V0 v5 z", "M1,2 C3,4 5,6 7,8 S1 2 3 4Z",
              "m 10 10 20 20 10 -10", " M 1 2 Q 3 4 5 6 T 7 8 \n"):
        assert pathscan._plain_commands(d) == list(pathscan._scan(d, [])), d
    for d in ("M1-2 3 4", "M1 2 A 1 1 0 0 1 3 4", "M,1 2", "M1 2,,3 4", "L1 2", "M1 2 3",
              "M1 2 Z 3", "M 1e400 0"):
        assert pathscan._plain_commands(d) is None, d


@settings(max_examples=400, deadline=None)
@given(st.lists(st.sampled_from(["1", "-2.5", ".5", "3.", "1e3", "-1E-2", "1e400", "1-2",
                                 "1.5.5", " ", ",", ", ", "\n", ",,", "e", "x"]),
                max_size=16).map("".join))
def test_plain_point_numbers_are_the_split_readers(text):
    """str.split reads a plain list as the separator-checking split does, with no error."""
    plain = pathdata._plain_numbers(text)
    if plain is not None:
        assert (plain, None) == pathdata._numbers_in_turn(text)


def test_arcs_beyond_double_range_are_lines():
    """Radii whose centre form overflows or whose squares underflow raised before; the arc is
    flat in the limit, a line to its endpoint (resvg draws radii up to 1e-5 as lines)."""
    for r in ("1e308 1e308", "13 1e-320", "1e-170 5"):
        path, err = parse_path("M0 0 A %s 0 1 1 10 5 L 20 0" % r)
        assert err is None
        assert list(path.verbs) == [Verb.MOVE, Verb.LINE, Verb.LINE]
        assert path.points.tolist() == [[0, 0], [10, 5], [20, 0]]
