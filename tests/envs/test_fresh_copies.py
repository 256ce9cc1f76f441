"""The fresh copy of an environment each run starts from (``symseed.envs.attributes.FreshCopies``):
unpickled from one snapshot of the template where that gives what ``copy.deepcopy`` gives,
deep-copied otherwise."""

import copy
import io
import pickle

import gymnasium as gym
import numpy as np
import pytest

import symseed
from symseed.engine.spec import Var
from symseed.envs import attributes
from symseed.envs.attributes import FreshCopies
from symseed.errors import StepFunctionError
from symseed.targets import env_target

MINIGRID_BOX = [Var("agent_pos[0]", "int", 1, 3), Var("agent_pos[1]", "int", 1, 3),
                Var("agent_dir", "int", 0, 3)]


def fresh_of(env_id, attrs, state=()):
    target = env_target(env_id, state, state_attrs=attrs)
    fresh = target.verify.__self__  # the target's FreshCopies (verify is its bound method)
    assert isinstance(fresh, FreshCopies)
    return fresh


def flat(fresh, env):
    """The copy pickled without memoization (so identical strings held twice do not differ),
    the shared tables as references."""
    buf = io.BytesIO()
    dumper = attributes._Dumper(buf, [v for v, _ in fresh.shared.values()])
    dumper.fast = True
    dumper.dump(env)
    return buf.getvalue()


ENVS = [("Taxi-v4", ["s"], ()), ("FrozenLake-v1", ["s"], ()), ("CliffWalking-v1", ["s"], ()),
        ("CartPole-v1", None, ()), ("minigrid:MiniGrid-Empty-5x5-v0", ["agent_pos", "agent_dir"],
                                    MINIGRID_BOX)]


@pytest.mark.parametrize("env_id,attrs,state", ENVS, ids=[e[0] for e in ENVS])
def test_a_copy_is_unpickled_and_is_what_a_deep_copy_gives(env_id, attrs, state):
    fresh = fresh_of(env_id, attrs, state)
    assert fresh.pickled
    memo = {id(v): v for v, _ in fresh.shared.values()}
    deep = copy.deepcopy(fresh.template, memo)
    a, b = fresh.copy(), fresh.copy()
    assert a is not b and a is not fresh.template
    assert flat(fresh, a) == flat(fresh, deep) == flat(fresh, b)
    for k, (v, _snap) in fresh.shared.items():  # the shared tables are the template's own
        assert getattr(a, k) is v and getattr(b, k) is v
    # the symbolic generator is shared, as its __deepcopy__ shares it
    assert a._np_random is fresh.template._np_random


def test_each_copy_starts_from_the_template_whatever_a_run_did_to_the_last():
    fresh = fresh_of("Taxi-v4", ["s"])
    first = fresh.copy()
    want = flat(fresh, first)
    first.s = 123
    first.desc[1, 1] = b"X"
    first.locs.append((9, 9))
    first.action_space.n = 2
    again = fresh.copy()
    assert flat(fresh, again) == want
    assert again.desc is not first.desc and again.locs is not first.locs
    assert again.action_space is not first.action_space


class _SelfCopying:
    """Immutable as far as deepcopy is concerned: its deep copy is itself."""

    def __init__(self):
        self.tag = [1, 2]

    def __deepcopy__(self, memo):
        return self


class _Counting:
    """A __deepcopy__ that pickling would not reproduce (it counts the copies)."""

    made = 0

    def __init__(self):
        self.x = np.arange(3)

    def __deepcopy__(self, memo):
        _Counting.made += 1
        new = _Counting.__new__(_Counting)
        new.x = self.x.copy()
        return new


class _Holder:
    def __init__(self, **kw):
        self.__dict__.update(kw)


def test_what_deepcopy_shares_the_copies_share():
    keep = _SelfCopying()
    fresh = FreshCopies(_Holder(keep=keep, n=np.int64(3), arr=np.zeros(4), v=[keep, 1]), [])
    assert fresh.pickled
    c = fresh.copy()
    assert c.keep is keep and c.v[0] is keep and c.v is not fresh.template.v
    assert c.arr is not fresh.template.arr and np.array_equal(c.arr, fresh.template.arr)
    assert type(c.n) is np.int64 and c.n == 3


def test_an_object_with_its_own_deepcopy_makes_the_copies_deep_copies():
    fresh = FreshCopies(_Holder(c=_Counting()), [])
    assert not fresh.pickled
    before = _Counting.made
    copies = [fresh.copy() for _ in range(3)]
    assert _Counting.made == before + 3  # its own __deepcopy__ made every copy
    assert len({id(c.c) for c in copies}) == 3


def test_a_template_that_does_not_pickle_is_deep_copied():
    class Local:  # a class pickle cannot find by its name
        def __init__(self):
            self.f = lambda: 1
            self.data = [1, 2, 3]

    fresh = FreshCopies(Local(), [])
    assert not fresh.pickled
    a, b = fresh.copy(), fresh.copy()
    a.data.append(4)
    assert b.data == [1, 2, 3] and a.f is fresh.template.f


class _WritesP(gym.Env):
    """A module-level environment (so its copies are unpickled) whose step writes into its
    shared table."""

    def __init__(self):
        self.observation_space = gym.spaces.Discrete(4)
        self.action_space = gym.spaces.Discrete(2)
        self.P = {i: list(range(300)) for i in range(4)}
        self.s = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return 0, {}

    def step(self, a):
        self.P[0].append(1)  # changes what every later run would see
        return 0, 0.0, False, False, {}


@pytest.mark.parametrize("pickled", [True, False], ids=["unpickled-copies", "deep-copies"])
def test_a_step_that_writes_into_a_shared_table_is_refused(pickled):
    """Whether the copies are unpickled (a module-level class) or deep-copied (a local one, which
    does not pickle), a step that changes what every later run would see is refused."""
    class Local(_WritesP):
        pass

    env_id = f"symseed-test/WritesP-{'pickled' if pickled else 'local'}-v0"
    gym.register(id=env_id, entry_point=_WritesP if pickled else Local)
    assert fresh_of(env_id, ["s"]).pickled is pickled
    with pytest.raises(StepFunctionError, match="changed env.unwrapped.P"):
        symseed.partition_env(env_id, state_attr="s")


def test_the_template_arrays_are_copied_once_per_copy_as_their_pickle_gives():
    a = np.arange(6).reshape(2, 3)
    ro = np.arange(3.0)
    ro.flags.writeable = False
    template = _Holder(a=a, again=a, ro=ro, f=np.asfortranarray(a), view=a[:, 1],
                       obj=np.array([1, "x"], dtype=object), rec=np.zeros(2, dtype=[("p", "i4")]))
    fresh = FreshCopies(template, [])
    assert fresh.pickled
    c, d = fresh.copy(), fresh.copy()
    assert c.a is c.again and c.a is not d.a and c.a is not a  # the template's sharing, per copy
    unpickled = pickle.loads(pickle.dumps(template, protocol=4))
    for k in ("a", "ro", "f", "view", "obj", "rec"):
        got, want = getattr(c, k), getattr(unpickled, k)
        assert type(got) is np.ndarray and got is not getattr(template, k)
        assert got.dtype == want.dtype and got.shape == want.shape and got.tolist() == want.tolist()
        assert got.strides == want.strides and got.flags.writeable == want.flags.writeable
    c.a[0, 0] = 99
    assert a[0, 0] == 0 and fresh.copy().a[0, 0] == 0


@pytest.mark.parametrize("env_id,attrs,state", ENVS, ids=[e[0] for e in ENVS])
def test_a_copy_is_built_by_the_plan_as_the_pickle_loads_it(env_id, attrs, state):
    fresh = fresh_of(env_id, attrs, state)
    assert fresh._plan is not None  # every environment here has a plain template
    loaded = attributes._Loader(io.BytesIO(fresh._snap), fresh._refs).load()
    a = fresh.copy()
    assert flat(fresh, a) == flat(fresh, loaded)
    assert vars(a).keys() == vars(loaded).keys()
    for k, v in vars(a).items():  # mutable parts are the copy's own, as loaded
        if isinstance(v, (list, dict, np.ndarray, gym.spaces.Space)) and k not in fresh.shared:
            assert v is not getattr(fresh.template, k)


class _Stateful:
    """Counts its ``__setstate__`` calls and keeps what it was given."""

    calls = 0

    def __init__(self):
        self.items = [1, [2, 3]]

    def __setstate__(self, state):
        _Stateful.calls += 1
        state["restored"] = True
        self.__dict__.update(state)


def test_the_plan_calls_setstate_with_a_state_of_its_own_each_copy():
    template = _Holder(obj=_Stateful(), t=(1, "a"), s={1, 2}, d={"k": [1]}, f=frozenset({3}))
    fresh = FreshCopies(template, [])
    assert fresh._plan is not None
    before = _Stateful.calls
    a, b = fresh.copy(), fresh.copy()
    assert _Stateful.calls == before + 2
    assert a.obj.restored and "restored" not in vars(template.obj)
    assert a.obj.items == [1, [2, 3]] and a.obj.items[1] is not b.obj.items[1]
    assert a.s == {1, 2} and a.s is not b.s and a.d["k"] is not template.d["k"]
    assert a.t is template.t and a.f is template.f  # immutable: shared, as equal as loaded


class _OwnNew:
    made = 0

    def __new__(cls):
        _OwnNew.made += 1
        return super().__new__(cls)


class _OwnReduce:
    def __init__(self, n):
        self.n = n

    def __reduce__(self):
        return (_OwnReduce, (self.n,))


@pytest.mark.parametrize("template", [
    _Holder(a=[1], b=None),  # (the reference case: planned)
    _Holder(a=[1], b=None, again=None),
    _Holder(obj=_OwnNew()),
    _Holder(obj=_OwnReduce(3)),
], ids=["plain", "plain-again", "own-new", "own-reduce"])
def test_a_template_the_plan_cannot_rebuild_exactly_is_unpickled(template):
    if hasattr(template, "again"):
        template.again = template.a  # one list reached twice: the pickle keeps the sharing
    fresh = FreshCopies(template, [])
    planned = type(template.__dict__.get("obj")) not in (_OwnNew, _OwnReduce) \
        and not hasattr(template, "again")
    assert (fresh._plan is not None) is planned and fresh.pickled
    c = fresh.copy()
    if hasattr(template, "again"):
        assert c.a is c.again and c.a is not template.a
    if isinstance(getattr(template, "obj", None), _OwnReduce):
        assert c.obj.n == 3 and c.obj is not template.obj
