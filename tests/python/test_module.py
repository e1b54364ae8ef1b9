"""The Python module (src/python) against the C++ envs it wraps: real MuJoCo, no fakes."""

import threading
import unittest

import numpy as np

import dgrl


def rollout(env, seed, steps, mode="train", action_seed=0):
    obs, _ = env.reset(seed=seed, options={"mode": mode})
    rng = np.random.default_rng(action_seed)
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
        # an ant can end up on its back, and info says so; it starts upright
        self.assertTrue(env.spec_dict["can_flip"])
        self.assertIs(info["flipped"], False)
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

    def test_compute_terminated_and_truncated_follow_step(self):
        env = dgrl.make("pointmaze-u")
        achieved = np.array([[0.0, 0.0], [0.0, 0.0]])
        desired = np.array([[0.1, 0.0], [5.0, 0.0]])
        np.testing.assert_array_equal(env.compute_terminated(achieved, desired), [True, False])
        self.assertIs(env.compute_terminated(achieved[1], desired[1]), False)
        np.testing.assert_array_equal(env.compute_truncated(achieved, desired), [False, False])

    def test_compute_reward_is_vectorized(self):
        env = dgrl.make("pointmaze-u")
        achieved = np.array([[0.0, 0.0], [0.0, 0.0], [3.0, 4.0]])
        desired = np.array([[0.1, 0.0], [5.0, 0.0], [3.0, 4.0]])
        np.testing.assert_array_equal(env.compute_reward(achieved, desired, None), [0, -1, 0])
        with self.assertRaises(dgrl.Error) as e:
            env.compute_reward(achieved, desired[:2])
        self.assertIn("rows", str(e.exception))

    def test_the_same_seed_gives_the_same_trajectory(self):
        # the same actions throughout: only the env's seed differs between a and c
        a = rollout(dgrl.make("antmaze"), 7, 40)
        b = rollout(dgrl.make("antmaze"), 7, 40)
        c = rollout(dgrl.make("antmaze"), 8, 40)
        np.testing.assert_array_equal(a, b)
        self.assertFalse(np.array_equal(a[0], c[0]))  # the start's joint noise comes from the seed

    def test_unseeded_envs_differ_as_gymnasium_ones_do(self):
        goals = [dgrl.make("pointmaze-u").reset()[0]["desired_goal"] for _ in range(3)]
        self.assertFalse(all(np.array_equal(goals[0], g) for g in goals[1:]))
        env = dgrl.make("pointmaze-u")
        env.reset(seed=4)
        after, _ = env.reset()  # continues the seeded stream
        env2 = dgrl.make("pointmaze-u")
        env2.reset(seed=4)
        np.testing.assert_array_equal(after["desired_goal"], env2.reset()[0]["desired_goal"])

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
        for seed in (-1, 2**64, 1.5, True):
            with self.assertRaises(dgrl.Error) as e:
                env.reset(seed=seed)
            self.assertIn("2**64", str(e.exception))
        with self.assertRaises(dgrl.Error):
            dgrl.make("antmaze", protocol="nope")

    def test_render_gives_an_rgb_frame(self):
        env = dgrl.make("pointmaze-u", render_mode="rgb_array", width=64, height=48)
        with self.assertRaises(dgrl.Error) as e:
            env.render()  # nothing to show before the first reset
        self.assertIn("reset", str(e.exception))
        env.reset(seed=0)
        frame = env.render()
        self.assertEqual((frame.shape, frame.dtype), ((48, 64, 3), np.uint8))
        self.assertGreater(frame.std(), 0)  # walls and floor, not a blank buffer


class VecEnvApi(unittest.TestCase):
    def run_copies(self, threads, steps=330):  # PointMaze-U's limit is 300: every copy resets
        vec = dgrl.VecEnv("pointmaze-u", num_envs=3, num_threads=threads)
        obs, _ = vec.reset(seed=5)
        rng = np.random.default_rng(0)
        trace, ended = [obs["observation"].copy()], 0
        for _ in range(steps):
            obs, reward, terminated, truncated, infos = vec.step(rng.uniform(-1, 1, (3, 2)))
            self.assertEqual((reward.shape, terminated.dtype), ((3,), np.bool_))
            done = terminated | truncated
            # the final_* keys appear only on steps where a copy ended (SyncVectorEnv's infos)
            np.testing.assert_array_equal(infos.get("_final_observation", np.zeros(3, bool)),
                                          done)
            ended += int(done.sum())
            trace.append(obs["observation"].copy())
        return np.array(trace), vec, ended

    def test_copies_are_seeded_by_index_whatever_the_thread_count(self):
        one, vec, ended = self.run_copies(1)
        two, vec2, _ = self.run_copies(2)
        self.assertGreaterEqual(ended, 3)  # the autoresets are part of what is compared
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
        done = terminated | truncated
        i = int(np.flatnonzero(done)[0])
        final = infos["final_observation"][i]
        self.assertFalse(np.array_equal(final["observation"], obs["observation"][i]))
        # the ended episode's info belongs to its final observation, not to the new episode's
        self.assertAlmostEqual(infos["final_info"][i]["distance"],
                               np.linalg.norm(final["achieved_goal"] - final["desired_goal"]))
        for j in np.flatnonzero(~done):  # rows that did not end: no final entries
            self.assertIsNone(infos["final_observation"][j])
            self.assertIsNone(infos["final_info"][j])
        with self.assertRaises(dgrl.Error) as e:
            vec.step(np.zeros((3, 2)))
        self.assertIn("(2, 2)", str(e.exception))

    def test_a_bad_row_steps_no_copy(self):
        vec = dgrl.VecEnv("pointmaze-u", num_envs=3)
        before, _ = vec.reset(seed=2)
        actions = np.full((3, 2), 0.5)
        actions[1, 0] = np.nan
        with self.assertRaises(dgrl.Error) as e:
            vec.step(actions)
        self.assertIn("actions[1, 0]", str(e.exception))
        ref = dgrl.VecEnv("pointmaze-u", num_envs=3)
        ref.reset(seed=2)
        actions[1, 0] = 0.5
        np.testing.assert_array_equal(vec.step(actions)[0]["observation"],
                                      ref.step(actions)[0]["observation"])

    def test_threads_sharing_one_vec_env_take_turns(self):
        vec = dgrl.VecEnv("pointmaze-u", num_envs=4, num_threads=2)
        vec.reset(seed=0)
        errors = []

        def worker():
            try:
                for _ in range(300):
                    vec.step(np.zeros((4, 2)))
            except Exception as e:  # noqa: BLE001 - reported below
                errors.append(e)

        threads = [threading.Thread(target=worker) for _ in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=60)
        self.assertFalse(any(t.is_alive() for t in threads), "a thread hung")
        self.assertEqual(errors, [])


if __name__ == "__main__":
    unittest.main()
