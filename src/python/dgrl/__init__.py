"""dgrl's goal-conditioned tasks from Python, in Gymnasium's goal-env conventions.

    import dgrl
    env = dgrl.make("antmaze", protocol="hrac")          # real MuJoCo, stepped in C++
    obs, info = env.reset(seed=0, options={"mode": "eval"})
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    info["is_success"], env.compute_reward(obs["achieved_goal"], obs["desired_goal"], info)

    vec = dgrl.VecEnv("pointmaze-u", num_envs=8, num_threads=2)   # C++ threads, GIL released

Observations are dicts of float64 arrays: ``observation``, ``achieved_goal`` and
``desired_goal``. ``terminated`` means the goal was reached (the task's success threshold, also
``info["is_success"]``); ``truncated`` means the time limit (``spec["max_episode_steps"]``).
``options["mode"]`` picks the start and goal distributions: ``"train"`` (the default of
``make``) or ``"eval"`` (the protocol's fixed evaluation start and goal, as ``dgrl eval`` uses).

With gymnasium installed, ``GoalEnv`` is a ``gymnasium.Env`` with ``gymnasium.spaces`` and
``register()`` adds every task as ``dgrl/<name>-v0``; without it the same classes work with the
small ``Box``/``Dict`` spaces of dgrl.spaces. Build: the CMake target ``dgrl_python``
(src/python, needs pybind11-dev); import with the Python it was built for, with
``PYTHONPATH=build/python``.
"""

from . import _dgrl
from ._dgrl import Error, env_names, env_protocols

try:  # gymnasium is optional: Debian does not package it
    import gymnasium as _gym
    from gymnasium import spaces as _spaces

    _Base = _gym.Env
except ImportError:  # pragma: no cover - depends on the machine
    _gym = None
    from . import spaces as _spaces

    _Base = object

import json as _json

import numpy as _np

__version__ = _dgrl.__version__
__all__ = ["Agent", "Error", "GoalEnv", "VecEnv", "env_names", "env_protocols", "load", "make",
           "register"]

_MODES = ("train", "eval")


def _mode(options, default):
    mode = (options or {}).get("mode", default)
    if mode not in _MODES:
        raise Error(f"reset: options['mode'] is {mode!r}; use 'train' or 'eval'")
    return mode


def _seed(seed, first):
    """The seed reset() hands to C++: the caller's, checked, or on an unseeded first reset one
    drawn from OS entropy (Gymnasium's rule: unseeded envs differ). None afterwards: the env
    continues its own stream."""
    if seed is None:
        if not first:
            return None
        return int(_np.random.SeedSequence().generate_state(1, _np.uint64)[0])
    if isinstance(seed, bool) or not isinstance(seed, (int, _np.integer)) or not 0 <= seed < 2**64:
        raise Error(f"reset: seed is {seed!r}; use an integer in [0, 2**64) or None")
    return int(seed)


def _observation_space(spec):
    inf = _np.inf
    box = lambda n: _spaces.Box(-inf, inf, shape=(n,), dtype=_np.float64)  # noqa: E731
    return _spaces.Dict(
        {
            "observation": box(spec["obs_dim"]),
            "achieved_goal": box(spec["goal_dim"]),
            "desired_goal": box(spec["goal_dim"]),
        }
    )


def _action_space(spec):
    """Discrete(num_actions) for the grid tasks (keychest, minigrid-*, visual-*), else the
    [-1, 1]^act_dim box."""
    if spec["num_actions"] > 0:
        return _spaces.Discrete(spec["num_actions"])
    return _spaces.Box(-1.0, 1.0, shape=(spec["act_dim"],), dtype=_np.float32)


def _within(spec, achieved_goal, desired_goal):
    d = _np.linalg.norm(_np.asarray(achieved_goal, dtype=_np.float64)
                        - _np.asarray(desired_goal, dtype=_np.float64), axis=-1)
    out = d <= spec["success_threshold"]
    return bool(out) if out.ndim == 0 else out


def _reward(core, spec, achieved_goal, desired_goal):
    """Rewards for goals of any leading shape, as Gymnasium-Robotics' maze envs compute them
    (HER relabels (B, T, goal_dim) batches at once): the shapes broadcast, the last axis is the
    goal; the result has the leading shape, a float for one goal."""
    achieved = _np.asarray(achieved_goal, dtype=_np.float64)
    desired = _np.asarray(desired_goal, dtype=_np.float64)
    dim = spec["goal_dim"]
    for what, a in (("achieved_goal", achieved), ("desired_goal", desired)):
        if a.ndim == 0 or a.shape[-1] != dim:
            raise Error(f"compute_reward: {what} has shape {a.shape}; its last axis must hold "
                        f"the {dim} goal values: shape ({dim},), (n, {dim}) or (..., {dim})")
    try:
        achieved, desired = _np.broadcast_arrays(achieved, desired)
    except ValueError:
        raise Error(f"compute_reward: achieved_goal's rows {achieved.shape[:-1]} and "
                    f"desired_goal's rows {desired.shape[:-1]} do not broadcast; pass one "
                    "desired per achieved (or one for all)") from None
    lead = achieved.shape[:-1]
    # C++ takes (n, goal_dim) rows; the reshape copies only where broadcasting made views
    out = core.compute_reward(achieved.reshape(-1, dim), desired.reshape(-1, dim))
    return float(out[0]) if lead == () else out.reshape(lead)


class GoalEnv(_Base):
    """One task. ``render_mode="rgb_array"`` makes ``render()`` return an (H, W, 3) uint8 frame
    (EGL, else OSMesa; ``MUJOCO_GL`` picks one), from the ``top`` or ``track`` camera."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, name, protocol=None, maze_file=None, mode="train", render_mode=None,
                 width=480, height=480, camera="top"):
        if render_mode not in (None, "rgb_array"):
            raise Error(f"GoalEnv: render_mode is {render_mode!r}; use None or 'rgb_array'")
        self._core = _dgrl._Env(name, protocol or "", maze_file or "")
        self.spec_dict = self._core.spec()
        self.mode = _mode({"mode": mode}, "train")
        self.render_mode = render_mode
        self._frame = (width, height, camera)
        self._seeded = False
        self.observation_space = _observation_space(self.spec_dict)
        self.action_space = _action_space(self.spec_dict)

    @property
    def protocol(self):
        return self.spec_dict["protocol"]

    def reset(self, *, seed=None, options=None):
        if _gym is not None:
            super().reset(seed=seed)  # seeds self.np_random, as gymnasium.Env expects
        obs = self._core.reset(_seed(seed, not self._seeded), _mode(options, self.mode))
        self._seeded = True
        return obs, _reset_info()

    def step(self, action):
        # a discrete task's action is one index (a scalar from Discrete.sample())
        a = _np.asarray(action, dtype=_np.float64)
        return self._core.step(a.reshape(1) if self.spec_dict["num_actions"] > 0 else a)

    def compute_reward(self, achieved_goal, desired_goal, info=None):
        """The rewards step() gives, for goals of shape (goal_dim,) (a float), (n, goal_dim) or any
        (..., goal_dim) (an array of the leading shape)."""
        return _reward(self._core, self.spec_dict, achieved_goal, desired_goal)

    def compute_terminated(self, achieved_goal, desired_goal, info=None):
        """Success, as step()'s ``terminated``: within the task's threshold (gymnasium-robotics'
        GoalEnv method)."""
        return _within(self.spec_dict, achieved_goal, desired_goal)

    def compute_truncated(self, achieved_goal, desired_goal, info=None):
        """False: truncation is the time limit alone, which step() reports."""
        shape = _np.shape(achieved_goal)[:-1]
        return False if shape == () else _np.zeros(shape, dtype=bool)

    def render(self):
        if self.render_mode != "rgb_array":
            raise Error("render: the env was made with render_mode=None; "
                        "pass render_mode='rgb_array' to make()")
        width, height, camera = self._frame
        return self._core.render(width, height, camera)

    def get_rng_state(self):
        """The env's random stream (bytes): with set_rng_state, replays an episode exactly."""
        return self._core.rng_state()

    def set_rng_state(self, state):
        self._core.set_rng_state(state)

    def close(self):
        pass


def _reset_info():
    """The info reset() gives: a new episode has not reached its goal."""
    return {"is_success": False}


# step()'s info keys, in the order GoalEnv.step gives them (src/python/module.cpp)
_STEP_INFO_KEYS = ("is_success", "distance", "flipped")


def _add_info(infos, info, i, n):
    """Gymnasium 0.29's ``VectorEnv._add_info``: env i's value of each key K into ``infos[K]``
    (a bool/int/float array for those types, else an object array of None) and True into its
    mask ``infos["_K"]``; a key seen first here gets arrays of the other envs' defaults."""
    for key, value in info.items():
        if key not in infos:
            kind = type(value)
            if kind in (bool, int, float) or issubclass(kind, _np.number):
                infos[key] = _np.zeros(n, dtype=kind)
            else:
                infos[key] = _np.full(n, None, dtype=object)
            infos["_" + key] = _np.zeros(n, dtype=bool)
        infos[key][i] = value
        infos["_" + key][i] = True
    return infos


class VecEnv:
    """``num_envs`` copies stepped on ``num_threads`` C++ threads. Copy i is seeded with
    ``VecEnv.env_seed(seed, i)`` (an unseeded first reset draws ``seed`` from OS entropy), so its
    trajectory is the same for any thread count. Not a ``gymnasium.vector.VectorEnv``: its
    spaces are the single ones (``single_observation_space``, ``single_action_space``).

    Autoreset and infos are Gymnasium 0.29's ``SyncVectorEnv``'s, so code written for it runs
    unchanged: a copy whose episode ended restarts inside ``step()``; the returned observation
    is the new episode's first, while reward, terminated and truncated are the ended step's.
    ``infos`` holds each info key K as an array over copies with a bool mask ``infos["_K"]``
    (which copies gave K). An ended copy's entries are its reset's info (``is_success`` False,
    no ``distance`` or ``flipped``); its last observation and info are at
    ``infos["final_observation"][i]`` and ``infos["final_info"][i]`` (object arrays, None for
    copies that go on; both keys only on steps where some copy ended)."""

    env_seed = staticmethod(_dgrl._VecEnv.env_seed)

    def __init__(self, name, num_envs, num_threads=1, protocol=None, maze_file=None,
                 mode="train"):
        self._core = _dgrl._VecEnv(name, num_envs, num_threads, protocol or "", maze_file or "")
        self.spec_dict = self._core.spec()
        self.mode = _mode({"mode": mode}, "train")
        self.num_envs = self._core.num_envs
        self.num_threads = self._core.num_threads
        self.single_observation_space = _observation_space(self.spec_dict)
        self.single_action_space = _action_space(self.spec_dict)
        self._seeded = False

    def reset(self, *, seed=None, options=None):
        obs = self._core.reset(_seed(seed, not self._seeded), _mode(options, self.mode))
        self._seeded = True
        infos = {}
        for i in range(self.num_envs):
            _add_info(infos, _reset_info(), i, self.num_envs)
        return obs, infos

    def step(self, actions):
        a = _np.asarray(actions, dtype=_np.float64)
        if self.spec_dict["num_actions"] > 0:
            a = a.reshape(self.num_envs, 1)  # one index per copy
        obs, reward, terminated, truncated, raw = self._core.step(a)
        return obs, reward, terminated, truncated, self._infos(raw)

    def _infos(self, raw):
        """SyncVectorEnv.step_wait's infos from C++'s per-copy arrays (the step's values for
        every copy, ``ended`` and ``last_observation``): the step's info for copies that go on,
        then for each ended copy its reset's info with final_observation and final_info, added
        as ``_add_info`` adds one env's dict (only the ended copies loop in Python)."""
        n, ended = self.num_envs, raw["ended"]
        going = ~ended
        infos = {}
        if going.any():
            for key in _STEP_INFO_KEYS:
                infos[key] = _np.where(going, raw[key], _np.zeros((), dtype=raw[key].dtype))
                infos["_" + key] = going.copy()
        last = raw["last_observation"]
        for i in _np.flatnonzero(ended):
            info = _reset_info()
            info["final_observation"] = {k: last[k][i].copy() for k in last}
            info["final_info"] = {k: raw[k][i].item() for k in _STEP_INFO_KEYS}
            _add_info(infos, info, i, n)
        return infos

    def compute_reward(self, achieved_goal, desired_goal, info=None):
        """As ``GoalEnv.compute_reward``: any leading shape."""
        return _reward(self._core, self.spec_dict, achieved_goal, desired_goal)

    def close(self):
        pass


class Agent:
    """A trained run directory (or a ``dgrl export`` model) acting as ``dgrl eval`` runs it: each
    ``act(obs)`` asks the high level for a subgoal (the goal-graph planner, HRAC's manager, or
    the episode goal for ``"none"``), then the low level for its deterministic action.

        agent = dgrl.load("runs/antmaze/graph_s0", planner={"prune_after": 1})
        env = agent.make_env()
        obs, _ = env.reset(seed=agent.config["eval_seed"], options={"mode": "eval"})
        agent.reset(obs)
        while True:
            obs, reward, terminated, truncated, info = env.step(agent.act(obs))
            agent.subgoal, agent.plan          # what it chased, and the planned graph nodes
            if terminated or truncated:
                break

    ``high_level`` defaults to the one the run trained with; ``planner`` overrides planner
    settings for acting (``dgrl eval RUN planner.KEY=VALUE``); ``checkpoint`` names a file in
    the run's checkpoints/. libtorch and OpenBLAS are pinned to one thread each."""

    def __init__(self, run_dir, high_level=None, checkpoint=None, planner=None):
        overrides = [f"{k}={_setting(v)}" for k, v in (planner or {}).items()]
        self._core = _dgrl._Agent(str(run_dir), high_level or "", checkpoint or "", overrides)
        self.config = self._core.config()
        self.spec_dict = self.config["spec"]

    def make_env(self, protocol=None, **kwargs):
        """A ``GoalEnv`` of the run's task, protocol and maze (or the named ``protocol``)."""
        return GoalEnv(self.config["env"], protocol=protocol or self.config["env_protocol"],
                       maze_file=self.config["maze_file"], **kwargs)

    def reset(self, obs):
        """Call with each episode's first observation: the high level starts a new episode."""
        self._core.reset(obs)

    def act(self, obs):
        return self._core.act(obs)

    @property
    def subgoal(self):
        """The latest act()'s subgoal: ``goal`` (world units) and ``code`` (its code tuple, or
        None when the low level chases a raw goal)."""
        return self._core.subgoal()

    @property
    def plan(self):
        """The current plan as graph-node indices (rows of ``graph()``); empty without one."""
        return self._core.plan()

    def stats(self):
        """Planner counters since the agent was made (searches, replans, failures, ...)."""
        return self._core.stats()

    def graph(self):
        """The goal graph as arrays: ``codes`` (N, G), ``prototypes`` (N, goal_dim), ``visits``
        (N,), ``edges`` (E, 2) node indices, ``cost``, ``count``, ``mean_steps``, ``pruned``."""
        return self._core.graph()

    def evaluate(self, episodes=10, high_level=None, protocol=None, seed=None, adapt=False):
        """``dgrl eval``'s protocol in C++ (its own env and seeds): the result as a dict.

        seed: another evaluation stream (default: the run's, 1000000 + its training seed);
        adapt: keep the planner's pruned edges across episodes (test-time adaptation, labelled
        ``adaptation`` in the result)."""
        s = -1 if seed is None else int(seed)
        if s < -1:
            raise ValueError("evaluate: seed must be >= 0 (got %d)" % s)
        return _json.loads(
            self._core.evaluate(high_level or "", episodes, protocol or "", s, bool(adapt)))


def _setting(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


def load(run_dir, **kwargs):
    """``Agent(run_dir, **kwargs)``."""
    return Agent(run_dir, **kwargs)


def make(name, **kwargs):
    """``GoalEnv(name, **kwargs)``; an unknown name raises ``dgrl.Error`` listing the valid ones."""
    return GoalEnv(name, **kwargs)


def register():
    """Registers every task with gymnasium as ``dgrl/<name>-v0`` with its
    ``max_episode_steps`` (the default protocol's), so ``gymnasium.make`` wraps it in the
    TimeLimit of the task and ``env.spec.max_episode_steps`` says the limit, as for Gymnasium's
    own envs; keyword arguments of ``gymnasium.make`` go to ``GoalEnv`` (a protocol with another
    limit: pass ``max_episode_steps`` to ``gymnasium.make`` too). Returns the ids."""
    if _gym is None:
        raise Error("register: gymnasium is not installed; pip install gymnasium, or use "
                    "dgrl.make(name) directly")
    ids = []
    for name in env_names():
        env_id = f"dgrl/{name}-v0"
        if env_id not in _gym.registry:
            limit = _dgrl._Env(name).spec()["max_episode_steps"]
            _gym.register(id=env_id, entry_point=GoalEnv, max_episode_steps=int(limit),
                          kwargs={"name": name})
        ids.append(env_id)
    return ids
