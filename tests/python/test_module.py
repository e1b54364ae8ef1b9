"""The Python module (src/python) against the C++ envs it wraps: real MuJoCo, no fakes."""

import unittest

import numpy as np

import dgrl


def rollout(env, seed, steps, mode="train"):
    obs, _ = env.reset(seed=seed, options={"mode": mode})
    rng = np.random.default_rng(seed)
    out = [obs["observation"].copy()]
    for _ in range(steps):
        obs, *_ = env.step(rng.uniform(-1, 1, env.action_space.shape))
        out.append(obs["observation"].copy())
    return np.array(out)


class Registry(unittest.TestCase):
    def test_tasks_and_protocols_are_the_cli_ones(self):
        names = dgrl.env_names()
        for name in ("pointmaze-u", "antmaze", "antpush", "antfall", "ant-u"):
            self.assertIn(name, names)
        self.assertEqual(dgrl.env_protocols("antmaze")[:2], ["hrac", "dhrl"])
        self.assertTrue(dgrl.__version__.startswith("0."))

    def test_an_unknown_task_is_a_value_error_naming_the_valid_ones(self):
        with self.assertRaises(ValueError) as e:
            dgrl.make("antmaze-typo")
        self.assertIsInstance(e.exception, dgrl.Error)
        self.assertIn("antmaze", str(e.exception))
        self.assertNotIn("\n", str(e.exception))


class GoalEnvApi(unittest.TestCase):
    def test_reset_and_step_follow_gymnasium(self):
        env = dgrl.make("antmaze", protocol="hrac")
        spec = env.spec_dict
        self.assertEqual((spec["obs_dim"], spec["goal_dim"], spec["act_dim"]), (30, 2, 8))
        self.assertEqual(spec["success_threshold"], 5)
        self.assertIn("hrac", env.protocol)
        obs, info = env.reset(seed=3, options={"mode": "eval"})
        self.assertEqual(set(obs), {"observation", "achieved_goal", "desired_goal"})
        self.assertEqual(obs["observation"].dtype, np.float64)
        self.assertTrue(env.observation_space.contains(obs))
        np.testing.assert_allclose(obs["desired_goal"], [0, 16])  # the HRAC protocol's goal
        self.assertLess(np.abs(obs["achieved_goal"]).max(), 0.2)  # its start box
        self.assertFalse(info["is_success"])
        step = env.step(env.action_space.sample())
        self.assertEqual(len(step), 5)
        obs, reward, terminated, truncated, info = step
        self.assertIsInstance(reward, float)
        self.assertFalse(terminated or truncated)
        self.assertAlmostEqual(info["distance"],
                               float(np.linalg.norm(obs["achieved_goal"] - obs["desired_goal"])))
        # dense reward on AntMaze: minus the distance, and compute_reward agrees with step
        self.assertAlmostEqual(reward, -info["distance"])
        self.assertAlmostEqual(env.compute_reward(obs["achieved_goal"], obs["desired_goal"], info),
                               reward)

    def test_episodes_end_on_success_or_at_the_time_limit(self):
        env = dgrl.make("pointmaze-u")
        limit, threshold = env.spec_dict["max_episode_steps"], env.spec_dict["success_threshold"]
        env.reset(seed=0)
        for t in range(1, limit + 1):
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            self.assertEqual(info["is_success"], info["distance"] <= threshold)
            self.assertEqual(terminated, info["is_success"])
            self.assertEqual(reward, 0.0 if info["is_success"] else -1.0)  # sparse
            if terminated or truncated:
                break
        self.assertTrue(terminated or (truncated and t == limit))

    def test_compute_reward_is_vectorized(self):
        env = dgrl.make("pointmaze-u")
        achieved = np.array([[0.0, 0.0], [0.0, 0.0], [3.0, 4.0]])
        desired = np.array([[0.1, 0.0], [5.0, 0.0], [3.0, 4.0]])
        np.testing.assert_array_equal(env.compute_reward(achieved, desired, None), [0, -1, 0])
        with self.assertRaises(dgrl.Error) as e:
            env.compute_reward(achieved, desired[:2])
        self.assertIn("rows", str(e.exception))

    def test_the_same_seed_gives_the_same_trajectory(self):
        a = rollout(dgrl.make("antmaze"), 7, 40)
        b = rollout(dgrl.make("antmaze"), 7, 40)
        c = rollout(dgrl.make("antmaze"), 8, 40)
        np.testing.assert_array_equal(a, b)
        self.assertFalse(np.array_equal(a, c))

    def test_the_rng_state_replays_an_episode(self):
        env = dgrl.make("pointmaze-u")
        env.reset(seed=1)
        state = env.get_rng_state()
        first, _ = env.reset()
        env.set_rng_state(state)
        again, _ = env.reset()
        np.testing.assert_array_equal(first["desired_goal"], again["desired_goal"])

    def test_bad_input_is_one_line_naming_the_fix(self):
        env = dgrl.make("pointmaze-u")
        env.reset(seed=0)
        with self.assertRaises(dgrl.Error) as e:
            env.step(np.zeros(5))
        self.assertIn("(2,)", str(e.exception))
        with self.assertRaises(dgrl.Error) as e:
            env.reset(options={"mode": "test"})
        self.assertIn("'eval'", str(e.exception))
        with self.assertRaises(dgrl.Error):
            env.render()  # made without render_mode
        with self.assertRaises(dgrl.Error):
            dgrl.make("antmaze", protocol="nope")

    def test_render_gives_an_rgb_frame(self):
        env = dgrl.make("pointmaze-u", render_mode="rgb_array", width=64, height=48)
        env.reset(seed=0)
        frame = env.render()
        self.assertEqual((frame.shape, frame.dtype), ((48, 64, 3), np.uint8))
        self.assertGreater(frame.std(), 0)  # walls and floor, not a blank buffer


class VecEnvApi(unittest.TestCase):
    def run_copies(self, threads, steps=60):
        vec = dgrl.VecEnv("pointmaze-u", num_envs=3, num_threads=threads)
        obs, _ = vec.reset(seed=5)
        rng = np.random.default_rng(0)
        trace, ended = [obs["observation"].copy()], 0
        for _ in range(steps):
            obs, reward, terminated, truncated, infos = vec.step(rng.uniform(-1, 1, (3, 2)))
            self.assertEqual((reward.shape, terminated.dtype), ((3,), np.bool_))
            done = terminated | truncated
            np.testing.assert_array_equal(infos["_final_observation"], done)
            ended += int(done.sum())
            trace.append(obs["observation"].copy())
        return np.array(trace), vec, ended

    def test_copies_are_seeded_by_index_whatever_the_thread_count(self):
        one, vec, _ = self.run_copies(1)
        two, vec2, _ = self.run_copies(2)
        self.assertEqual((vec.num_threads, vec2.num_threads), (1, 2))
        np.testing.assert_array_equal(one, two)
        self.assertFalse(np.array_equal(one[:, 0], one[:, 1]))  # copies differ from each other
        env = dgrl.make("pointmaze-u")
        obs, _ = env.reset(seed=dgrl.VecEnv.env_seed(5, 1))
        np.testing.assert_array_equal(obs["observation"], one[0, 1])

    def test_an_ended_copy_restarts_in_the_same_step(self):
        vec = dgrl.VecEnv("pointmaze-u", num_envs=2)
        limit = vec.spec_dict["max_episode_steps"]
        vec.reset(seed=0)
        for _ in range(limit):
            obs, _, terminated, truncated, infos = vec.step(np.zeros((2, 2)))
            if (terminated | truncated).any():
                break
        i = int(np.flatnonzero(terminated | truncated)[0])
        last = infos["final_observation"]["observation"][i]
        self.assertFalse(np.array_equal(last, obs["observation"][i]))
        with self.assertRaises(dgrl.Error) as e:
            vec.step(np.zeros((3, 2)))
        self.assertIn("(2, 2)", str(e.exception))


if __name__ == "__main__":
    unittest.main()
