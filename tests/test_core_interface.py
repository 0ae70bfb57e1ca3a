"""The shared core through public names: ConvexPolygon's checked constructors, one LP module,
one edges/cone validator, the Region interface every region offers, CrossSection by
composition, and margin's explicit arguments."""

import re
from pathlib import Path

import numpy as np
import pytest

import stance2d
import stance2d.lp
import stance3d as s3
from stance2d import ConvexPolygon, StanceError
from stance3d.polyhedral import section as polyhedral

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("stance2d", "stance3d", "robots")


def stance3():
    return s3.Stance.from_arrays(
        [[0, 0, 0], [1, 0, 0.1], [0, 1, 0]], [[0, 0, 1], [0.1, 0, 1], [0, 0.2, 1]], 0.5
    )


# ------------------------------------------------------------------ packaging
def test_every_package_directory_is_installed():
    """A wheel (``pip install .``, not ``-e``) holds only the packages pyproject declares: an
    explicit list once left out stance3d.robust, so an installed stance3d could not import."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib
    from setuptools import find_packages

    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    if "packages" in config and isinstance(config["packages"], list):
        declared = set(config["packages"])
    else:
        found = config["packages"]["find"]
        declared = set(find_packages(str(ROOT), include=found["include"], exclude=found.get("exclude", ())))
    on_disk = {
        ".".join(p.parent.relative_to(ROOT).parts)
        for pkg in PACKAGES
        for p in (ROOT / pkg).rglob("__init__.py")
    }
    assert len(on_disk) >= 8
    assert on_disk <= declared, f"not installed: {sorted(on_disk - declared)}"


# ------------------------------------------------------------------ no private names across packages
def test_no_package_imports_another_packages_private_names():
    own = re.compile(
        r"^\s*(?:from|import)\s+(\w+)[\w.]*\s+import\s+(.*)$|^\s*(?:from|import)\s+(\w+)((?:\.\w+)*)"
    )
    call = re.compile(r"\b(ConvexPolygon|CrossSection|ExactSection|Stance|Contact)\._[a-z]\w*\(")
    bad, files = [], 0
    for pkg in PACKAGES:
        for path in (ROOT / pkg).rglob("*.py"):
            files += 1
            for no, line in enumerate(path.read_text().splitlines(), 1):
                m = own.match(line)
                if m and m.group(1) in PACKAGES and m.group(1) != pkg:
                    names = re.findall(r"\b\w+\b", m.group(2).split("#")[0])
                    if any(n.startswith("_") for n in names) or "._" in line.split("import")[0]:
                        bad.append(f"{path.relative_to(ROOT)}:{no}: {line.strip()}")
                elif m and m.group(3) in PACKAGES and m.group(3) != pkg and "._" in (m.group(4) or ""):
                    bad.append(f"{path.relative_to(ROOT)}:{no}: {line.strip()}")
                if call.search(line) and pkg != "stance2d":
                    bad.append(f"{path.relative_to(ROOT)}:{no}: {line.strip()}")
    assert files > 30
    assert not bad, "\n".join(bad)


# ------------------------------------------------------------------ checked construction
def test_direct_construction_refuses_what_is_not_a_polygon():
    P = ConvexPolygon.from_points([[0, 0], [2, 0], [2, 1], [0, 1]])
    plane = ConvexPolygon.plane()
    none = np.zeros((0, 2))
    bad = {
        "a plane holding a vertex": (
            plane.normals,
            plane.offsets,
            [[5.0, 5.0]],
            plane.rays,
            False,
            [[0.0, 0.0]],
        ),
        "a vertex off the boundary": (P.normals, P.offsets, P.vertices * 0.5, none, False, P.vertices),
        "a vertex outside": (
            P.normals,
            P.offsets,
            P.vertices + np.array([3.0, 0.0]),
            none,
            False,
            P.vertices,
        ),
        "non-unit normals": (2 * P.normals, 2 * P.offsets, P.vertices, none, False, P.vertices),
        "clockwise vertices": (P.normals, P.offsets, P.vertices[::-1], none, False, P.vertices),
        "NaN": (P.normals, P.offsets, np.where(P.vertices == 0, np.nan, P.vertices), none, False, P.vertices),
        "mismatched offsets": (P.normals, P.offsets[:2], P.vertices, none, False, P.vertices),
        "wrong shape": (P.normals, P.offsets, P.vertices.ravel(), none, False, P.vertices),
        "empty with vertices": (P.normals, P.offsets, P.vertices, none, True, P.vertices),
        "bounded without vertices": (P.normals, P.offsets, none, none, False, P.vertices),
        "a ray that leaves": (P.normals, P.offsets, P.vertices, [[1.0, 0.0]], False, P.vertices),
        "is_empty not a bool": (P.normals, P.offsets, P.vertices, none, "no", P.vertices),
    }
    for what, args in bad.items():
        with pytest.raises(StanceError, match="ConvexPolygon"):
            ConvexPolygon(*args)
            pytest.fail(f"accepted {what}")
    Q = ConvexPolygon(P.normals, P.offsets, P.vertices, none, False, P.vertices)
    assert Q == P


def test_from_ring_checks_what_direct_construction_checks():
    """ConvexPolygon.from_ring (the shadow pipeline's constructor) takes read-only float arrays
    straight to the compiled check: it must refuse every bounded fault the direct constructor
    refuses, with the constructor's message, on that fast route and on the converting one."""
    P = ConvexPolygon.from_points([[0, 0], [2, 0], [2, 1], [0, 1]])
    bad = {
        "a vertex off the boundary": (P.normals, P.offsets, P.vertices * 0.5),
        "a vertex outside": (P.normals, P.offsets, P.vertices + np.array([3.0, 0.0])),
        "non-unit normals": (2 * P.normals, 2 * P.offsets, P.vertices),
        "clockwise vertices": (P.normals, P.offsets, P.vertices[::-1].copy()),
        "NaN": (P.normals, P.offsets, np.where(P.vertices == 0, np.nan, P.vertices)),
        "mismatched offsets": (P.normals, P.offsets[:2].copy(), P.vertices),
        "wrong shape": (P.normals, P.offsets, P.vertices.ravel()),
        "no vertices": (P.normals, P.offsets, np.zeros((0, 2))),
    }
    none = np.zeros((0, 2))
    fast = 0
    for what, args in bad.items():
        with pytest.raises(StanceError) as direct:
            ConvexPolygon(*args, none, False, args[2])
        for frozen in (False, True):
            arrs = [np.array(a, dtype=float) for a in args]
            if frozen:
                for a in arrs:
                    a.setflags(write=False)
                fast += arrs[2].ndim == 2 and len(arrs[2]) > 0
            with pytest.raises(StanceError) as ring:
                ConvexPolygon.from_ring(*arrs)
                pytest.fail(f"accepted {what}")
            assert str(ring.value) == str(direct.value), what
    assert fast >= 6  # most faults met the fast route
    Q = ConvexPolygon.from_ring(P.normals, P.offsets, P.vertices)  # (P's arrays are read-only)
    assert Q == P and Q.anchors is Q.vertices and not Q.is_empty and Q.rays.shape == (0, 2)
    assert ConvexPolygon.from_ring(P.normals.tolist(), P.offsets.tolist(), P.vertices.tolist()) == P


def test_from_vertices_takes_a_counter_clockwise_convex_list_only():
    rng = np.random.default_rng(3)
    for _ in range(20):
        hull = ConvexPolygon.from_points(rng.normal(size=(12, 2)))
        assert ConvexPolygon.from_vertices(hull.vertices) == hull
        k = int(rng.integers(len(hull.vertices)))
        assert ConvexPolygon.from_vertices(np.roll(hull.vertices, k, axis=0)).hausdorff(hull) == 0.0
    assert ConvexPolygon.from_vertices([[1.0, 2.0]]).status == "point"
    assert ConvexPolygon.from_vertices([[0, 0], [1, 1]]).status == "segment"
    star = np.array([[np.cos(a), np.sin(a)] for a in 4 * np.pi * np.arange(5) / 5])  # a pentagram
    for bad in (
        [],
        [[0, 0], [0, 0]],
        [[0, 0], [1, 0], [1, 0], [0, 1]],
        [[0, 0], [1, 0], [2, 0]],
        [[0, 0], [0, 1], [1, 0]],
        [[0, 0], [2, 0], [1, 0.1], [1, 1]],
        star,
        [[0, np.nan]],
    ):
        with pytest.raises(StanceError, match=r"vertices|ConvexPolygon"):
            ConvexPolygon.from_vertices(bad)


def test_sections_are_polygons_that_pass_the_checks():
    rng = np.random.default_rng(5)
    stances = [
        s3.Stance.from_arrays(
            rng.uniform(-0.5, 0.5, (4, 3)) * [1, 1, 0.1],
            np.column_stack([rng.normal(0, 0.2, (4, 2)), np.ones(4)]),
            0.6,
        )
        for _ in range(30)
    ]
    checked = 0
    for r in s3.cross_sections(stances):
        P = r.polygon
        if P.status == "polygon":
            # rebuilt through the checked constructor: the same value
            assert ConvexPolygon(P.normals, P.offsets, P.vertices, P.rays, False, P.anchors) == P
            assert ConvexPolygon.from_vertices(P.vertices).hausdorff(P) <= 1e-12
            checked += 1
    assert checked >= 10


# ------------------------------------------------------------------ one LP module, one validator
def test_every_lp_goes_through_stance2d_lp_with_one_set_of_options(monkeypatch):
    calls = []
    real = stance2d.lp.linprog

    def spy(*a, **k):
        calls.append(k.get("options"))
        return real(*a, **k)

    monkeypatch.setattr(stance2d.lp, "linprog", spy)
    st2 = stance2d.Stance.from_arrays([[0, 0], [1, 0]], [[0, 1], [0, 1]], 0.5)
    runs = {
        "2D strip": lambda: stance2d.feasible_strip(st2),
        "2D oracle": lambda: stance2d.is_feasible(st2, [0.5, 1.0]),
        "3D oracle": lambda: s3.is_feasible(stance3(), [0.3, 0.3]),
        "projection": lambda: s3.cross_section(stance3(), method="projection"),
        "vertex enumeration": lambda: s3.cross_section(stance3(), method="vertex-enumeration"),
    }
    for what, run in runs.items():
        calls.clear()
        run()
        assert calls, f"{what} solved no LP through stance2d.lp"
        assert all(o == dict(stance2d.lp.LP_OPTIONS) for o in calls), what


def test_polish_recovers_the_basic_optimum_to_rounding():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(4, 12))
    x0 = np.zeros(12)
    x0[[1, 5, 7]] = [0.3, 1.2, 0.7]
    b = A @ x0
    noisy = x0 + np.where(x0 > 0, 1e-8, 1e-9)
    x = stance2d.lp.polish(A, b, np.zeros(12), noisy)
    assert np.abs(A @ x - b).max() <= 1e-14 and np.count_nonzero(x) == 3


def test_one_validator_for_edges_and_cone():
    st = stance3()
    for kw, word in (
        (dict(edges=2), "edges"),
        (dict(edges=True), "edges"),
        (dict(edges=8.0), "edges"),
        (dict(cone="x"), "cone"),
    ):
        for run in (
            s3.cross_section,
            s3.projection,
            s3.margin,
            s3.is_feasible,
            lambda st, **kw: s3.cone_edges(st.normals, st.mu, **kw),
            lambda st, **kw: s3.cross_sections([st], **kw),
        ):
            with pytest.raises(StanceError, match=word):
                run(st, [0.0, 0.0], **kw) if run in (s3.margin, s3.is_feasible) else run(st, **kw)
    assert s3.contact.cone_parameters(8, "circumscribed") == (1 / np.cos(np.pi / 8), np.pi / 8)


# ------------------------------------------------------------------ the Region interface
def regions():
    st = stance3()
    return {
        "polygon": ConvexPolygon.from_points([[0, 0], [1, 0], [0, 1]]),
        "shadow": s3.cross_section(st),
        "vertex-enumeration": s3.cross_section(st, method="vertex-enumeration"),
        "projection": s3.cross_section(st, method="projection", tol=1e-6),
        "exact": s3.cross_section(st, friction="exact", tol=1e-5),
    }


def test_every_region_offers_the_same_interface():
    rs = regions()
    probe = np.array([[0.2, 0.2], [5.0, 5.0]])
    for name, r in rs.items():
        assert isinstance(r, s3.Region), name
        assert r.status == "polygon" and not r.is_empty and 0 < r.area < 1, name
        assert np.array_equal(np.asarray(r.contains(probe)) > 0, [True, False]), name
        lo, hi = s3.margin_bounds(r, probe)
        assert np.all(lo <= hi + 1e-15) and lo[0] > 0 > hi[1], name
    for name in ("polygon", "shadow", "vertex-enumeration", "projection"):
        assert rs[name].inner is rs[name] and rs[name].outer is rs[name]
    assert rs["shadow"].hausdorff_bound == rs["vertex-enumeration"].hausdorff_bound == 0.0
    assert rs["projection"].hausdorff_bound == rs["projection"].certificate > 0
    assert rs["exact"].hausdorff_bound <= 1e-5
    assert not isinstance(np.eye(2), s3.Region)


def test_cross_section_holds_its_polygon_and_delegates_its_api():
    r = s3.cross_section(stance3())
    P = r.polygon
    assert type(P) is ConvexPolygon and not isinstance(r, ConvexPolygon)
    for name in polyhedral.POLYGON_ATTRIBUTES:
        a, b = getattr(r, name), getattr(P, name)
        assert a is b or a == b, name
    other = ConvexPolygon.from_points([[0, 0], [2, 0], [0, 2]])
    probe = np.array([[0.1, 0.1], [3.0, 0.0]])
    for name, args in {
        "contains": (probe,),
        "support": ([1.0, 2.0],),
        "max_height": (),
        "distance": (probe,),
        "hausdorff": (other,),
        "intersection": (other,),
        "translated": ([1.0, 0.0],),
        "transformed": (np.eye(2),),
    }.items():
        assert name in polyhedral.POLYGON_METHODS
        a, b = getattr(r, name)(*args), getattr(P, name)(*args)
        assert np.array_equal(a, b) if isinstance(a, np.ndarray) else a == b, name
    assert (
        other.hausdorff(r) == r.hausdorff(other) == P.hausdorff(other)
    )  # a section is a polygon argument too
    assert other.intersection(r) == other.intersection(P)


def test_shadow_fallback_recomputes_by_projection():
    P = s3.projection(stance3())
    failed = polyhedral.Shadow(
        "failed", np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), np.zeros((0, 2)), 3, np.inf, "a test"
    )
    r = polyhedral._fallback(P, 8, "inscribed", failed)
    assert (
        r.method == "projection"
        and r.stats["requested"] == "shadow"
        and r.stats["fallback_reason"] == "a test"
    )
    assert r.hausdorff(s3.cross_section(stance3())) <= 1e-9


# ------------------------------------------------------------------ strict arguments
def test_margin_takes_explicit_arguments_and_refuses_the_other_models():
    st = stance3()
    assert s3.margin(st, [0.2, 0.2]) == s3.polygon_margin(s3.cross_section(st), [0.2, 0.2])
    assert s3.margin(st, [0.2, 0.2], edges=16, cone="circumscribed") == s3.polygon_margin(
        s3.cross_section(st, edges=16, cone="circumscribed"), [0.2, 0.2]
    )
    for kw, word in (
        (dict(friction="exact", edges=8), "edges"),
        (dict(friction="exact", method="shadow"), "method"),
        (dict(solver="native"), "solver"),
        (dict(friction="bogus"), "friction"),
        (dict(method="shadow", tol=1e-3), "tol"),
    ):
        with pytest.raises(StanceError, match=word):
            s3.margin(st, [0.2, 0.2], **kw)
    with pytest.raises(TypeError):
        s3.margin(st, [0.2, 0.2], bogus=1)
    for com in ([1, 2, 3, 4], "x", [np.nan, 0], [[0, 0], [1, 1]]):
        with pytest.raises(StanceError, match="com") as err:
            s3.margin(st, com)
        assert "points" not in str(err.value)


def test_margin_maps_a_world_com_into_the_section_frame():
    st = stance3()
    w = s3.Wrench3((0.3, -0.2, -1.0))
    r = s3.cross_section(st, wrench=w)
    com = np.array([0.2, 0.3, 0.4])
    assert s3.margin(st, com, wrench=w) == s3.polygon_margin(r, r.from_world(com)[0])
    assert s3.margin(st, com) == s3.margin(st, com[:2])  # gravity: the height does not matter


def test_exact_polyhedral_methods_refuse_a_tolerance():
    for method in ("shadow", "vertex-enumeration"):
        with pytest.raises(StanceError, match="tol"):
            s3.cross_section(stance3(), method=method, tol=1e-6)
    with pytest.raises(StanceError, match="tol"):
        s3.cross_section(stance3(), method="projection", tol=-1.0)


def test_the_interpreted_and_compiled_checks_agree():
    from stance2d import polygon

    P = ConvexPolygon.from_points([[0, 0], [2, 0], [2, 1], [0, 1]])
    none = np.zeros((0, 2))
    cases = [(P.normals, P.offsets, P.vertices, none, P.vertices, True),
             (P.normals, P.offsets, P.vertices[::-1].copy(), none, P.vertices, True),
             (P.normals, P.offsets, P.vertices * 0.5, none, P.vertices, True),
             (2 * P.normals, P.offsets, P.vertices, none, P.vertices, True),
             (P.normals, P.offsets, P.vertices, np.array([[1.0, 0.0]]), P.vertices, False)]
    codes = []
    for N, c, V, R, A, ring in cases:
        args = (N, c, V, R, A, ring, True)
        got = polygon._numbers(*args)
        assert got == polygon._numbers_kernel(*args)
        codes.append(got[0])
    assert codes == [0, 8, 6, 2, 4]


def test_the_ring_check_against_half_planes_is_the_full_scan():
    """A large bounded convex ring is checked against its half-planes by following the maximising
    vertex around (O(n + m log m), ``_ring_fits``); on random rings with redundant, touching and violated
    half-planes and perturbed vertices it finds exactly the faults of the O(n m) scan (which
    ``ring=False`` runs alone, the ring being convex)."""
    from stance2d import polygon

    rng = np.random.default_rng(7)
    none = np.zeros((0, 2))
    codes = []
    accepted = 0
    for _ in range(400):
        a = np.sort(rng.uniform(0, 2 * np.pi, rng.integers(3, 40)))
        Q = ConvexPolygon.from_points(np.c_[np.cos(a), np.sin(a)] * rng.uniform(0.5, 5))
        V = Q.vertices.copy()
        b = rng.uniform(0, 2 * np.pi, rng.integers(0, 40))
        extra = np.c_[np.cos(b), np.sin(b)]
        slack = rng.choice([0.0, 1e-12, 2e-10, 1e-3], len(b)) - (rng.random(len(b)) < 0.01) * 1e-3
        N = np.vstack([Q.normals, extra])
        c = np.concatenate([Q.offsets, np.max(extra @ V.T, axis=1) + slack])
        if rng.random() < 0.8:  # in angular order, as the fast path needs (else the scan runs)
            order = np.argsort(np.arctan2(N[:, 1], N[:, 0]))
            N, c = N[order], c[order]
        if rng.random() < 0.1:
            V[rng.integers(len(V))] *= rng.choice([0.999, 1.001, 1 - 1e-11])
        fits = polygon._fits_kernel(N, c, V)
        assert fits == polygon._ring_fits(N, c, V)  # interpreted, same path
        fast = polygon._numbers_kernel(N, c, V, none, V, True, not fits)  # the scan skipped when it fits
        assert fast == polygon._numbers(N, c, V, none, V, True, True)  # the full scan
        if polygon._numbers(N, c, V, none, V, True, False)[0] == 0:  # a convex ring
            assert fast == polygon._numbers(N, c, V, none, V, False, True)
            codes.append(fast[0])
            accepted += fits
    assert codes.count(0) > 100 and {5, 6} <= set(codes)
    assert accepted > 100  # the O(n + m) path decided most of the valid rings
