"""The grid tasks (keychest, minigrid-keycorridor-s4r3, visual-*) from Python: discrete action
spaces, stepping with sampled actions, pictures drawn without GL."""

import unittest

import numpy as np

import dgrl


class GridTasks(unittest.TestCase):
    def test_keychest_has_four_discrete_actions_and_the_task_reward(self):
        env = dgrl.make("keychest", protocol="fixed-start", render_mode="rgb_array",
                        width=170, height=130)
        self.assertEqual(env.action_space.n, 4)
        self.assertEqual(env.spec_dict["num_actions"], 4)
        self.assertTrue(env.spec_dict["task_reward"])
        obs, _ = env.reset(seed=0)
        np.testing.assert_array_equal(obs["observation"], [11, 7, 0])
        env.action_space.seed(0)
        for _ in range(20):
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            self.assertIn(reward, (0.0, 1.0, 5.0))
        frame = env.render()
        self.assertEqual(frame.shape, (130, 170, 3))  # 10 px cells: 13 x 17 of them
        self.assertEqual(frame.dtype, np.uint8)

    def test_visual_maze_observation_is_the_frame_and_vec_env_steps(self):
        env = dgrl.make("visual-spiral")
        obs, _ = env.reset(seed=1)
        self.assertEqual(obs["observation"].shape, (80 * 80 * 3,))
        self.assertTrue(0.0 <= obs["observation"].min() and obs["observation"].max() <= 1.0)
        _, reward, *_ = env.step(3)
        self.assertEqual(reward, -1.0)
        self.assertEqual(env.compute_reward(np.array([3.0, 3.0]), np.array([3.0, 3.0])), 5.0)
        vec = dgrl.VecEnv("visual-loop", 3)
        vec.reset(seed=2)
        obs, reward, *_ = vec.step(np.array([0, 1, 2]))
        np.testing.assert_array_equal(reward, [-1.0, -1.0, -1.0])
        self.assertEqual(vec.single_action_space.n, 4)

    def test_minigrid_rejects_an_action_out_of_range(self):
        env = dgrl.make("minigrid-keycorridor-s4r3")
        env.reset(seed=3)
        with self.assertRaises(dgrl.Error) as e:
            env.step(7)
        self.assertIn("not an action index 0..7-1", str(e.exception))
        self.assertEqual(env.action_space.n, 7)


if __name__ == "__main__":
    unittest.main()
