"""The solver process: answers, incrementality across prefixes, and the hard time limit."""

from __future__ import annotations

from fractions import Fraction

from symseed.core import terms as T
from symseed.solvers.worker import SolverProcess

x = T.mk_var("wx", T.REAL)
y = T.mk_var("wy", T.REAL)
k = T.mk_var("wk", T.INT)


def lit(op, a, b):
    return T.mk_cmp(op, a, T.mk_const(b) if not isinstance(b, T.Term) else b)


def test_linear_sat_model_is_exact_and_satisfies_the_query():
    with SolverProcess() as s:
        a = s.check([lit("ge", x, 0.1), lit("le", x, 0.1), lit("gt", y, x)], 1.0)
    assert a.status == "sat" and not a.abstracted
    assert a.model["wx"] == Fraction(0.1)  # the float 0.1, exactly
    assert a.model["wy"] > Fraction(0.1)


def test_unsat_and_incremental_prefixes_agree_with_fresh_queries():
    q1 = [lit("ge", x, 0.0), lit("le", x, 1.0), lit("gt", x, 0.5)]
    q2 = q1[:2] + [lit("le", x, 0.5), lit("gt", x, 0.75)]
    q3 = q1 + [lit("lt", x, 0.75)]
    with SolverProcess() as inc:
        answers = [inc.check(q, 1.0).status for q in (q1, q2, q3, q1, q2)]
    fresh = []
    for q in (q1, q2, q3, q1, q2):
        with SolverProcess() as s:
            fresh.append(s.check(q, 1.0).status)
    assert answers == fresh == ["sat", "unsat", "sat", "sat", "unsat"]


def test_integer_floor_division_and_modulo_follow_python():
    # Python: -7 // 2 == -4 and -7 % 2 == 1
    q = [lit("eq", k, -7), lit("eq", T.mk_idiv(k, T.mk_const(2)), -4), lit("eq", T.mk_mod(k, T.mk_const(2)), 1)]
    qneg = [lit("eq", k, 7), lit("eq", T.mk_idiv(k, T.mk_const(-2)), -4), lit("eq", T.mk_mod(k, T.mk_const(-2)), -1)]
    with SolverProcess() as s:
        assert s.check(q, 1.0).status == "sat"
        assert s.check(qneg, 1.0).status == "sat"


def test_cosine_abstraction_is_sound_and_refinement_proves_a_narrow_infeasibility():
    c = T.mk_fn("cos", T.mk_mul(T.mk_const(3.0), x))
    impossible = [lit("ge", x, -1.2), lit("le", x, -1.13), lit("gt", c, -0.85)]  # cos <= -0.89 there
    with SolverProcess() as s:
        plain = s.check(impossible, 1.0)
        refined = s.check_refined(impossible, 1.0)
        too_big = s.check([lit("gt", c, 1.5)], 1.0)
    assert plain.status == "sat" and plain.abstracted   # the [-1, 1] abstraction cannot tell
    assert refined.status == "unsat"                     # interval refinement can
    assert too_big.status == "unsat"


def test_a_hung_solver_is_killed_at_the_hard_limit_and_the_process_restarts():
    with SolverProcess() as s:
        a = s._ask("sleep", [], 5.0, hard_seconds=0.3)
        assert a.status == "unknown" and a.reason == "solver timeout (killed after 0.3 s)"
        assert a.seconds < 2.0 and s.kills == 1
        assert s.check([lit("gt", x, 0.0)], 1.0).status == "sat"  # a fresh child answers


def test_cvc5_proves_transcendental_infeasibility():
    with SolverProcess() as s:
        a = s.check_cvc5([lit("gt", T.mk_fn("sin", x), 1.25)], 20_000, 5.0)
    assert a.status == "unsat"


def test_an_algebraic_model_is_returned_as_a_close_rational():
    # x * x == 2 has only irrational solutions: z3 answers with an algebraic number
    with SolverProcess() as s:
        a = s.check([lit("ge", x, 0.0), lit("eq", T.mk_mul(x, x), 2.0)], 1.0)
    assert a.status == "sat"
    assert abs(float(a.model["wx"]) - 2.0**0.5) < 1e-15


def test_a_real_solution_without_a_float64_point_is_reported_unknown():
    import symseed

    def f(v):
        return 1 if v * v == 2.0 else 0

    r = symseed.partition(f, state={"v": (0.0, 2.0)})
    assert [p.returns for p in r.partitions] == [0]
    assert len(r.unknown) == 1
    assert r.unknown[0].reason.startswith("the exact solution has no float64 neighbour that follows the path")


def test_in_process_z3_is_interrupted_at_the_hard_limit_and_answers_again():
    # x^3 + y^3 == z^3 over positive integers: z3's nonlinear integer search never ends
    a, b, c = (T.mk_var(n, T.INT) for n in ("fa", "fb", "fc"))
    cube = lambda v: T.mk_mul(v, T.mk_mul(v, v))  # noqa: E731
    q = [lit("ge", a, 1), lit("ge", b, 1), lit("ge", c, 1),
         T.mk_cmp("eq", T.mk_add(cube(a), cube(b)), cube(c))]
    with SolverProcess() as s:
        got = s._ask("check", q, 10**12, hard_seconds=0.3)
        assert got.status == "unknown" and got.reason == "solver timeout (stopped after 0.3 s)"
        assert got.seconds < 2.0 and s.kills == 1 and s._proc is None  # no child was needed
        assert s.check([lit("gt", x, 0.0)], 1.0).status == "sat"  # a fresh session answers


def test_fresh_sessions_give_the_same_answer_and_model():
    c = T.mk_fn("cos", T.mk_mul(T.mk_const(3.0), x))
    q = [lit("ge", x, -1.2), lit("le", x, 0.6), lit("gt", T.mk_add(T.mk_mul(c, c), y), 0.5),
         lit("lt", T.mk_mul(y, x), 0.25)]
    outs = []
    for _ in range(3):
        with SolverProcess() as s:
            got = s.check(q, 0.5)
            outs.append((got.status, tuple(sorted(got.model.items()))))
    assert len(set(outs)) == 1 and outs[0][0] == "sat"


# a sqrt whose argument may be negative where the query does not use it: in a disjunct (the
# block query of solver_chain.close_block, 'leave the path at one of these goals') or an ite arm
_SQRT_NEG_Y = T.mk_fn("sqrt", T.mk_neg(y))
_Y_BOX = [lit("ge", y, -1.0), lit("le", y, 1.0)]
#: sat only at y > 0.5: the sqrt disjunct (behind its domain test, as a run records it) needs y < -4
_OR_SQRT = _Y_BOX + [T.mk_or(lit("gt", y, 0.5), T.mk_and(lit("ge", T.mk_neg(y), 0.0),
                                                         lit("gt", _SQRT_NEG_Y, 2.0)))]


def test_a_sqrt_in_a_disjunct_does_not_confine_its_argument_in_the_other():
    """Found by the exact-constants property: sqrt(t)'s axiom s * s == t, asserted for the whole
    query, made t >= 0 hold everywhere, and the block query refuted a feasible branch (x * y >= 2
    for y > 0 next to a sqrt(-y) of the abs(y) < 0 branch)."""
    with SolverProcess() as s:
        answers = [s.check(_OR_SQRT, 1.0), s.check_refined(_OR_SQRT, 1.0),
                   s.check_float(_OR_SQRT, 1.0, {"wy": (-1.0, 1.0)})]
    assert [a.status for a in answers] == ["sat", "sat", "sat"]
    assert all(a.model["wy"] > Fraction(1, 2) for a in answers)


def test_a_sqrt_in_the_arm_an_ite_does_not_take_does_not_confine_its_argument():
    pick = T.mk_ite(lit("gt", y, 0.0), y, _SQRT_NEG_Y)
    q = _Y_BOX + [lit("gt", y, 0.0), lit("gt", pick, 0.5)]
    with SolverProcess() as s:
        a = s.check(q, 1.0)
    assert a.status == "sat" and a.model["wy"] > Fraction(1, 2)


def test_a_float_shadow_of_sqrt_does_not_confine_later_queries():
    """The float shadows' side conditions stay asserted for every later query of the analysis:
    once sqrt(-y) had a shadow, no later float64 check could hold a positive y."""
    with SolverProcess() as s:
        s.check_float(_OR_SQRT, 1.0, {"wy": (-1.0, 1.0)})
        later = s.check_float(_Y_BOX + [lit("gt", y, 0.5)], 1.0, {"wy": (-1.0, 1.0)})
    assert later.status == "sat" and later.model["wy"] > Fraction(1, 2)


def test_sqrt_stays_exact_on_its_domain():
    s2 = T.mk_fn("sqrt", y)
    with SolverProcess() as s:
        exact = s.check(_Y_BOX + [lit("ge", y, 0.0), lit("eq", s2, 0.5)], 1.0)
        negative_root = s.check(_Y_BOX + [lit("ge", y, 0.0), lit("lt", s2, 0.0)], 1.0)
        floats = s.check_float(_Y_BOX + [lit("ge", y, 0.25), lit("lt", s2, 0.49)], 1.0,
                               {"wy": (-1.0, 1.0)})
    assert exact.status == "sat" and exact.model["wy"] == Fraction(1, 4)
    assert negative_root.status == "unsat" and floats.status == "unsat"
