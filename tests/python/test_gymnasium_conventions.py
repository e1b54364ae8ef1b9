"""dgrl's Python API against the conventions of Gymnasium 0.29 and Gymnasium-Robotics, written
from their documented behaviour (Gymnasium is not installable here, so nothing is imported from
it):

- gymnasium/vector/sync_vector_env.py and vector_env.py: a vector env's infos hold each info
  key K as an array over envs with a boolean mask ``infos["_K"]`` (VectorEnv._add_info); a sub-env
  whose episode ended is reset inside step() and contributes its reset's info, with the ended
  episode's last observation and info under ``final_observation`` and ``final_info``, numpy
  object arrays that are None for the other envs;
- gymnasium.register(id, entry_point, ..., max_episode_steps=None, ..., kwargs): the time limit
  gymnasium.make wraps the env in;
- Gymnasium-Robotics' maze envs: compute_reward(achieved_goal, desired_goal, info) over any
  leading batch shape, the goal on the last axis (HER relabels (B, T, goal_dim) at once).
"""

import unittest
from unittest import mock

import numpy as np

import dgrl


def toward_goal(obs):
    """A greedy push toward each copy's goal: some copies reach it early, so their episodes end
    while others go on (a zero action ends every copy at the time limit together)."""
    return np.clip(2.0 * (obs["desired_goal"] - obs["achieved_goal"]), -1, 1)


def step_until(vec, obs, want, limit):
    """Steps with toward_goal until want(terminated, truncated) holds; the step's results."""
    for _ in range(limit):
        actions = toward_goal(obs)
        obs, reward, terminated, truncated, infos = vec.step(actions)
        if want(terminated, truncated):
            return actions, obs, reward, terminated, truncated, infos
    raise AssertionError("no such step within %d steps" % limit)


class VecEnvInfos(unittest.TestCase):
    N = 4

    def setUp(self):
        self.vec = dgrl.VecEnv("pointmaze-u", num_envs=self.N)
        self.limit = self.vec.spec_dict["max_episode_steps"]

    def test_reset_infos_are_arrays_with_masks(self):
        _, infos = self.vec.reset(seed=0)
        self.assertEqual(set(infos), {"is_success", "_is_success"})
        self.assertEqual(infos["is_success"].dtype, np.bool_)
        np.testing.assert_array_equal(infos["is_success"], np.zeros(self.N, bool))
        np.testing.assert_array_equal(infos["_is_success"], np.ones(self.N, bool))

    def test_a_step_where_no_episode_ends_has_no_final_keys(self):
        obs, _ = self.vec.reset(seed=0)
        _, _, terminated, truncated, infos = self.vec.step(np.zeros((self.N, 2)))
        self.assertFalse((terminated | truncated).any())
        self.assertEqual(set(infos), {"is_success", "_is_success", "distance", "_distance",
                                      "flipped", "_flipped"})
        self.assertEqual((infos["distance"].dtype, infos["flipped"].dtype),
                         (np.float64, np.bool_))
        for key in ("is_success", "distance", "flipped"):
            self.assertEqual(infos[key].shape, (self.N,))
            np.testing.assert_array_equal(infos["_" + key], np.ones(self.N, bool))

    def test_an_ended_copy_gives_its_reset_info_and_its_final_entries(self):
        obs, _ = self.vec.reset(seed=1)
        mixed = lambda te, tr: (te | tr).any() and not (te | tr).all()  # noqa: E731
        _, obs, _, terminated, truncated, infos = step_until(self.vec, obs, mixed, self.limit)
        done = terminated | truncated
        for key in ("final_observation", "final_info"):
            self.assertEqual((infos[key].dtype, infos[key].shape), (np.dtype(object), (self.N,)))
            np.testing.assert_array_equal(infos["_" + key], done)
        for i in range(self.N):
            final_obs, final_info = infos["final_observation"][i], infos["final_info"][i]
            if not done[i]:
                self.assertIsNone(final_obs)
                self.assertIsNone(final_info)
                self.assertTrue(infos["_distance"][i] and infos["_flipped"][i])
                continue
            # the ended episode's last observation and info, one env's own dicts
            self.assertEqual(set(final_obs), {"observation", "achieved_goal", "desired_goal"})
            self.assertEqual(final_obs["observation"].shape, (self.vec.spec_dict["obs_dim"],))
            self.assertFalse(np.array_equal(final_obs["observation"], obs["observation"][i]))
            self.assertEqual(set(final_info), {"is_success", "distance", "flipped"})
            self.assertAlmostEqual(
                final_info["distance"],
                np.linalg.norm(final_obs["achieved_goal"] - final_obs["desired_goal"]))
            self.assertEqual(final_info["is_success"], bool(terminated[i]))
            # the row itself is the reset's info: not yet successful, no distance or flip yet
            self.assertFalse(infos["is_success"][i])
            self.assertTrue(infos["_is_success"][i])
            self.assertFalse(infos["_distance"][i] or infos["_flipped"][i])

    def test_an_ended_copy_matches_a_single_env_stepped_alone(self):
        # copy i is env_seed(seed, i)'s env: its ended episode and its restart are a GoalEnv's
        seed, i = 3, 0
        env = dgrl.make("pointmaze-u")
        single, _ = env.reset(seed=dgrl.VecEnv.env_seed(seed, i))
        obs, _ = self.vec.reset(seed=seed)
        for _ in range(self.limit):
            actions = toward_goal(obs)
            obs, _, terminated, truncated, infos = self.vec.step(actions)
            single, _, s_term, s_trunc, s_info = env.step(actions[i])
            if s_term or s_trunc:
                break
        self.assertTrue(terminated[i] or truncated[i])
        for key in single:
            np.testing.assert_array_equal(infos["final_observation"][i][key], single[key])
        self.assertEqual(infos["final_info"][i], s_info)
        restarted, reset_info = env.reset()
        np.testing.assert_array_equal(obs["observation"][i], restarted["observation"])
        self.assertEqual(bool(infos["is_success"][i]), reset_info["is_success"])

    def test_sync_vector_env_code_runs_unchanged(self):
        # the bootstrap and episode bookkeeping of Gymnasium 0.29 training loops (CleanRL's
        # pattern), as written for SyncVectorEnv
        obs, _ = self.vec.reset(seed=2)
        ended, successes = 0, 0
        for _ in range(self.limit + 5):
            next_obs, reward, terminations, truncations, infos = self.vec.step(toward_goal(obs))
            real_next_obs = {k: v.copy() for k, v in next_obs.items()}
            for idx, done in enumerate(terminations | truncations):
                if done:
                    for k in real_next_obs:
                        real_next_obs[k][idx] = infos["final_observation"][idx][k]
            if "final_info" in infos:
                for info in infos["final_info"]:
                    if info is None:
                        continue
                    ended += 1
                    successes += info["is_success"]
            reward_again = self.vec.compute_reward(real_next_obs["achieved_goal"],
                                                   real_next_obs["desired_goal"], infos)
            np.testing.assert_array_equal(reward_again, reward)
            obs = next_obs
        self.assertGreaterEqual(ended, self.N)
        self.assertGreater(successes, 0)


class Register(unittest.TestCase):
    """register() against a stand-in for the gymnasium module with Gymnasium 0.29.1's
    register() signature (gymnasium/envs/registration.py)."""

    def fake_gymnasium(self):
        calls = {}

        def register(id, entry_point=None, reward_threshold=None, nondeterministic=False,
                     max_episode_steps=None, order_enforce=True, autoreset=False,
                     disable_env_checker=False, apply_api_compatibility=False,
                     additional_wrappers=(), vector_entry_point=None, **kwargs):
            calls[id] = {"entry_point": entry_point, "max_episode_steps": max_episode_steps,
                         "kwargs": kwargs.get("kwargs", {})}

        return mock.Mock(registry=calls, register=register), calls

    def test_each_task_is_registered_with_its_time_limit(self):
        fake, calls = self.fake_gymnasium()
        with mock.patch.object(dgrl, "_gym", fake):
            # a keyword the real register() lacks would raise TypeError here
            ids = dgrl.register()
            self.assertEqual(dgrl.register(), ids)  # a second call registers nothing twice
        self.assertEqual(ids, [f"dgrl/{name}-v0" for name in dgrl.env_names()])
        self.assertEqual(set(calls), set(ids))
        for env_id, call in calls.items():
            env = call["entry_point"](**call["kwargs"])  # what gymnasium.make builds
            self.assertIsInstance(env, dgrl.GoalEnv)
            self.assertEqual(call["max_episode_steps"], env.spec_dict["max_episode_steps"],
                             env_id)
            self.assertIsInstance(call["max_episode_steps"], int)
        self.assertEqual(calls["dgrl/pointmaze-u-v0"]["max_episode_steps"], 300)

    def test_without_gymnasium_it_says_how_to_get_it(self):
        with mock.patch.object(dgrl, "_gym", None):
            with self.assertRaises(dgrl.Error) as e:
                dgrl.register()
        self.assertIn("pip install gymnasium", str(e.exception))


class ComputeReward(unittest.TestCase):
    def test_any_leading_shape_gives_that_shape(self):
        for name in ("pointmaze-u", "antmaze"):
            env = dgrl.make(name)
            rng = np.random.default_rng(0)
            achieved = rng.uniform(-2, 10, (3, 5, 2))
            desired = achieved + rng.uniform(-1, 1, (3, 5, 2))
            out = env.compute_reward(achieved, desired, {})
            self.assertEqual(out.shape, (3, 5))
            flat = env.compute_reward(achieved.reshape(-1, 2), desired.reshape(-1, 2), {})
            np.testing.assert_array_equal(out, flat.reshape(3, 5))
            self.assertEqual(env.compute_reward(achieved[1, 2], desired[1, 2], {}), out[1, 2])
            self.assertIsInstance(env.compute_reward(achieved[0, 0], desired[0, 0], {}), float)
            # deeper batches and empty ones too
            self.assertEqual(env.compute_reward(achieved[None], desired[None], {}).shape,
                             (1, 3, 5))
            self.assertEqual(env.compute_reward(np.zeros((0, 4, 2)), np.zeros((0, 4, 2)),
                                                {}).shape, (0, 4))

    def test_the_definition_is_the_tasks(self):
        env = dgrl.make("pointmaze-u")  # sparse: 0 within the threshold, else -1
        t = env.spec_dict["success_threshold"]
        achieved = np.zeros((2, 2, 2))
        desired = np.array([[[t / 2, 0], [2 * t, 0]], [[0, 0], [0, 3 * t]]])
        np.testing.assert_array_equal(env.compute_reward(achieved, desired, None),
                                      [[0, -1], [0, -1]])
        ant = dgrl.make("antmaze", protocol="hrac")  # dense: minus the distance
        np.testing.assert_allclose(ant.compute_reward(achieved, desired, None),
                                   -np.linalg.norm(desired, axis=-1))

    def test_goals_broadcast_as_numpy_arrays_do(self):
        env = dgrl.make("pointmaze-u")
        achieved = np.zeros((4, 3, 2))
        desired = np.array([0.1, 0.0])  # one goal for the whole batch
        np.testing.assert_array_equal(env.compute_reward(achieved, desired, None),
                                      np.zeros((4, 3)))
        vec = dgrl.VecEnv("pointmaze-u", num_envs=2)
        self.assertEqual(vec.compute_reward(achieved, desired, None).shape, (4, 3))

    def test_a_wrong_goal_size_is_one_line_naming_the_shape(self):
        env = dgrl.make("pointmaze-u")
        for achieved, desired in ((np.zeros((3, 5, 3)), np.zeros((3, 5, 3))),
                                  (np.zeros((3, 2)), np.zeros((4, 2))), (0.0, 0.0)):
            with self.assertRaises(dgrl.Error) as e:
                env.compute_reward(achieved, desired, None)
            self.assertNotIn("\n", str(e.exception))
            self.assertIn("compute_reward", str(e.exception))


if __name__ == "__main__":
    unittest.main()
