#!/usr/bin/python3
"""The same goal-conditioned TD3 update as `dgrl bench update` (no bottleneck), written the way
CleanRL/SB3-style Python code does it with PyTorch, for a same-machine throughput comparison.

Mirrors learning/low_level.cpp: actor and twin critics (MLP, ReLU), target networks, target policy
smoothing (noise 0.2 clipped at 0.5), TD target clipped to [-1/(1-gamma), 0], MSE critic loss,
actor loss -Q1 + action L2, policy delay 2, Polyak tau 0.005, Adam.

    OPENBLAS_NUM_THREADS=1 /usr/bin/python3 bench/python/td3_update.py --hidden 300,300 \
        --batch 128 --obs-dim 30 --goal-dim 2 --act-dim 8 --iters 500 --json
"""
import argparse
import json
import time

import torch
import torch.nn as nn


def mlp(inp, hidden, out):
    layers, prev = [], inp
    for h in hidden:
        layers += [nn.Linear(prev, h), nn.ReLU()]
        prev = h
    layers.append(nn.Linear(prev, out))
    return nn.Sequential(*layers)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--hidden", default="300,300")
    p.add_argument("--batch", type=int, default=128)
    p.add_argument("--obs-dim", type=int, default=30)
    p.add_argument("--goal-dim", type=int, default=2)
    p.add_argument("--act-dim", type=int, default=8)
    p.add_argument("--iters", type=int, default=500)
    p.add_argument("--threads", type=int, default=1, help="torch intra-op threads")
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(0)
    hidden = [int(h) for h in a.hidden.split(",")]
    od, gd, ad, n = a.obs_dim, a.goal_dim, a.act_dim, a.batch
    gamma, tau, noise, clip, l2, delay = 0.98, 0.005, 0.2, 0.5, 1.0, 2

    actor, actor_t = mlp(od + gd, hidden, ad), mlp(od + gd, hidden, ad)
    q1, q2 = mlp(od + gd + ad, hidden, 1), mlp(od + gd + ad, hidden, 1)
    q1_t, q2_t = mlp(od + gd + ad, hidden, 1), mlp(od + gd + ad, hidden, 1)
    for t, s in ((actor_t, actor), (q1_t, q1), (q2_t, q2)):
        t.load_state_dict(s.state_dict())
    actor_opt = torch.optim.Adam(actor.parameters(), lr=1e-3)
    critic_opt = torch.optim.Adam(list(q1.parameters()) + list(q2.parameters()), lr=1e-3)

    obs, next_obs = torch.rand(n, od) * 2 - 1, torch.rand(n, od) * 2 - 1
    goal, act = torch.rand(n, gd) * 2 - 1, torch.rand(n, ad) * 2 - 1
    rew = torch.rand(n, 1) * 2 - 1
    step = 0

    def update():
        nonlocal step
        with torch.no_grad():
            eps = (torch.randn(n, ad) * noise).clamp(-clip, clip)
            na = (torch.tanh(actor_t(torch.cat([next_obs, goal], 1))) + eps).clamp(-1, 1)
            x = torch.cat([next_obs, goal, na], 1)
            y = (rew + gamma * torch.min(q1_t(x), q2_t(x))).clamp(-1 / (1 - gamma), 0)
        x = torch.cat([obs, goal, act], 1)
        loss = nn.functional.mse_loss(q1(x), y) + nn.functional.mse_loss(q2(x), y)
        critic_opt.zero_grad()
        loss.backward()
        critic_opt.step()
        step += 1
        if step % delay == 0:
            a_ = torch.tanh(actor(torch.cat([obs, goal], 1)))
            aloss = -q1(torch.cat([obs, goal, a_], 1)).mean() + l2 * a_.pow(2).mean()
            actor_opt.zero_grad()
            aloss.backward()
            actor_opt.step()
            with torch.no_grad():
                for t, s in ((actor_t, actor), (q1_t, q1), (q2_t, q2)):
                    for pt, ps in zip(t.parameters(), s.parameters()):
                        pt.mul_(1 - tau).add_(ps, alpha=tau)

    for _ in range(min(a.iters, 20)):
        update()
    t0 = time.perf_counter()
    for _ in range(a.iters):
        update()
    secs = time.perf_counter() - t0
    ups = a.iters / secs
    if a.json:
        print(json.dumps({"updates_per_s": ups, "iters": a.iters, "seconds": secs,
                          "hidden": hidden, "batch": n, "obs_dim": od, "goal_dim": gd,
                          "act_dim": ad, "torch": torch.__version__,
                          "torch_threads": torch.get_num_threads()}, indent=2))
    else:
        print(f"updates_per_s {ups:.1f}  ({a.iters} iters, hidden {a.hidden}, batch {n})")


if __name__ == "__main__":
    main()
