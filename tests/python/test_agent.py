"""dgrl.Agent on a tiny real run (PointMaze-U, trained here by the dgrl binary for 900 steps)."""

import os
import shutil
import subprocess
import tempfile
import unittest

import numpy as np

import dgrl

TINY = ("total_steps=900 train.warmup_steps=300 train.eval_interval=300 train.eval_episodes=2 "
        "train.final_eval_episodes=2 train.checkpoint_interval=300 train.graph_interval=300 "
        "low.actor_critic.hidden=32,32 low.actor_critic.batch_size=32 low.vq.hidden=16 low.vq.codes=8 "
        "planner.min_nodes=2 replay.capacity=20000").split()
# HRAC's manager as the high level (tests/agent/trainer_test.cpp's tiny_learned_config)
LEARNED = ("high_level=learned hrac.k=5 hrac.scale=4 hrac.hidden=32,32 hrac.batch_size=16 "
           "hrac.adj_hidden=16 hrac.adj_epochs=2 hrac.adj_pairs_per_epoch=256 "
           "hrac.adj_interval=500 hrac.correction_samples=4 replay.goal_source=subgoal "
           "replay.her_strategy=none").split()


class AgentApi(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        exe, src = os.environ.get("DGRL_EXE"), os.environ.get("DGRL_SOURCE_DIR")
        if not exe or not src:
            raise unittest.SkipTest("DGRL_EXE and DGRL_SOURCE_DIR are set by ctest")
        cls.tmp = tempfile.mkdtemp(prefix="dgrl_py_agent_")
        cls.run_dir = os.path.join(cls.tmp, "run")
        cls.learned_dir = os.path.join(cls.tmp, "learned")
        config = os.path.join(src, "configs/pointmaze_u.yaml")
        for out, extra in ((cls.run_dir, []), (cls.learned_dir, LEARNED)):
            subprocess.run([exe, "train", config, *TINY, *extra, "--out", out], check=True,
                           capture_output=True)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def episode(self, agent, env):
        obs, _ = env.reset(seed=agent.config["eval_seed"], options={"mode": "eval"})
        agent.reset(obs)
        steps, subgoals = 0, []
        while True:
            action = agent.act(obs)
            self.assertEqual((action.shape, action.dtype), ((2,), np.float64))
            subgoals.append(agent.subgoal)
            obs, _, terminated, truncated, info = env.step(action)
            steps += 1
            if terminated or truncated:
                return steps, info, subgoals

    def test_stepping_from_python_is_what_dgrl_eval_runs(self):
        for run_dir, high_level in ((self.run_dir, "graph"), (self.run_dir, "none"),
                                    (self.learned_dir, "learned"), (self.learned_dir, "graph")):
            agent = dgrl.load(run_dir, high_level=high_level)
            self.assertEqual(agent.config["high_level"], high_level)
            steps, info, subgoals = self.episode(agent, agent.make_env())
            ref = agent.evaluate(episodes=1)
            self.assertEqual(ref["high_level"], high_level)
            self.assertEqual(ref["mean_steps"], steps)
            self.assertEqual(ref["success_rate"], float(info["is_success"]))
            self.assertAlmostEqual(ref["mean_final_distance"], info["distance"], places=12)
            if high_level == "none":  # the flat agent chases the episode goal itself
                self.assertIsNone(subgoals[0]["code"])

    def test_the_graph_and_plans_are_arrays_of_the_run(self):
        agent = dgrl.load(self.run_dir)
        self.assertEqual(agent.config["env"], "pointmaze-u")
        self.assertEqual(agent.config["steps"], 900)
        g = agent.graph()
        n, e = len(g["visits"]), len(g["cost"])
        self.assertGreater(n, 1)
        self.assertEqual(g["codes"].shape[0], n)
        self.assertEqual(g["prototypes"].shape, (n, 2))
        self.assertEqual(g["edges"].shape, (e, 2))
        self.assertTrue(((g["edges"] >= 0) & (g["edges"] < n)).all())
        self.assertTrue((g["codes"] >= 0).all() and (g["codes"] < 8).all())  # low.vq.codes=8
        self.assertTrue((g["count"] >= 1).all())
        env = agent.make_env()
        self.episode(agent, env)
        self.assertGreaterEqual(agent.stats()["searches"], 1)
        self.assertTrue(all(0 <= i < n for i in agent.plan))

    def test_planner_settings_and_bad_input(self):
        agent = dgrl.load(self.run_dir, planner={"horizon": 3, "prune_after": 1})
        self.assertEqual(agent.evaluate(episodes=1)["episodes"], 1)
        with self.assertRaises(dgrl.Error) as e:
            dgrl.load(self.run_dir, planner={"no_such_key": 1})
        self.assertIn("no_such_key", str(e.exception))
        with self.assertRaises(dgrl.Error) as e:
            dgrl.load(os.path.join(self.tmp, "missing"))
        self.assertIn("not a run directory", str(e.exception))
        with self.assertRaises(dgrl.Error) as e:
            dgrl.load(self.run_dir, high_level="learned")  # trained without a manager
        fresh = dgrl.load(self.run_dir)
        obs, _ = fresh.make_env().reset(seed=0)
        with self.assertRaises(dgrl.Error) as e:
            fresh.act(obs)  # the high level's episode starts at reset
        self.assertIn("reset", str(e.exception))
        obs_dim = agent.spec_dict["obs_dim"]
        with self.assertRaises(dgrl.Error) as e:
            agent.act({"observation": np.zeros(obs_dim + 1)})
        self.assertIn(f"needs ({obs_dim},)", str(e.exception))
        with self.assertRaises(dgrl.Error) as e:
            agent.act({"observation": np.zeros(obs_dim)})
        self.assertIn("achieved_goal", str(e.exception))
        with self.assertRaises(dgrl.Error):
            agent.evaluate(episodes=0)


if __name__ == "__main__":
    unittest.main()
