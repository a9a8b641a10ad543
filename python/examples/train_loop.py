#!/usr/bin/env python3
"""A complete (toy) training loop with cfgen in it (docs/python.md): supervised steps on cfgen's shards
through cfgen.torch.ShardDataset, then reinforcement-fine-tuning steps that score G_r = 8 sampled outputs
per scene with cfgen.reward (eq. 20) and use group-relative advantages, and the execute-or-reject rule of
eq. 23 with scene.check. The "policy" is a tiny MLP over the ego speed (a stand-in for the VLA model).

    PYTHONPATH=build/python python3 python/examples/train_loop.py --shards out/internvl --scenes examples/scenes
"""

import argparse

import numpy as np
import torch
from torch.utils.data import DataLoader

import cfgen
from cfgen.torch import ShardDataset, collate

T = torch.arange(1, 9, dtype=torch.float32) * 0.5
LIBRARY = [c.text for c in cfgen.library()]


class ToyPolicy(torch.nn.Module):
    """Ego speed -> (instruction logits, speed profile (8,), executability logit); the path is straight."""

    def __init__(self):
        super().__init__()
        self.body = torch.nn.Sequential(torch.nn.Linear(1, 32), torch.nn.Tanh())
        self.text = torch.nn.Linear(32, len(LIBRARY))
        self.speed = torch.nn.Linear(32, 8)
        self.exe = torch.nn.Linear(32, 1)

    def forward(self, v0):
        h = self.body(v0[:, None] / 10.0)
        return self.text(h), torch.relu(v0[:, None] + self.speed(h)), self.exe(h)[:, 0]


def paths_from(speed):
    return torch.stack([torch.cumsum(speed * 0.5, dim=1), torch.zeros_like(speed)], dim=2)


def sft_epoch(policy, opt, shards, batch_size):
    """Supervised speed + executability heads on the shard targets (one epoch, 2 workers)."""
    n = 0
    for b in DataLoader(ShardDataset(shards, shuffle=True, seed=0), batch_size=batch_size, num_workers=2,
                        collate_fn=collate):
        v0 = b["speed"][:, 0]  # stand-in for the ego state input
        _, speed, exe = policy(v0)
        loss = torch.nn.functional.smooth_l1_loss(speed, b["speed"]) + \
            torch.nn.functional.binary_cross_entropy_with_logits(exe, b["executable"].float())
        opt.zero_grad()
        loss.backward()
        opt.step()
        n += len(b["id"])
    return n


def rft_step(policy, opt, scenes, group=8, gamma=0.5):
    """One RFT step: G_r samples per scene, rewards, group-relative advantages, a policy-gradient loss."""
    losses, rewards, executed = [], [], 0
    for scene in scenes:
        v0 = torch.full((group,), scene.ego_speed_mps)
        logits, speed, exe = policy(v0)
        texts_dist = torch.distributions.Categorical(logits=logits)
        idx = texts_dist.sample()
        noise = torch.randn(group, 8) * 0.5
        sampled_speed = (speed + noise).clamp(min=0.0).detach()
        score = torch.sigmoid(exe)
        r = cfgen.reward(scene, [LIBRARY[i] for i in idx], paths_from(sampled_speed).numpy(),
                         sampled_speed.numpy(), score.detach().numpy(), group_size=group)
        adv = torch.from_numpy(r.advantages).float()
        logp = texts_dist.log_prob(idx) + torch.distributions.Normal(speed, 0.5).log_prob(sampled_speed).sum(1)
        losses.append(-(adv * logp).mean())
        rewards.append(r.total.mean())
        # eq. 23: execute the decoded motion only when the text is in the library and e >= gamma, and (the
        # embedded planner) only when it passes the rules; otherwise fall back.
        check = scene.check(paths_from(sampled_speed).numpy(), sampled_speed.numpy())
        executed += int((r.accepted & check.executable).sum())
    opt.zero_grad()
    torch.stack(losses).mean().backward()
    opt.step()
    return float(np.mean(rewards)), executed


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shards", required=True, help="a cfgen shard directory (cfgen generate --format internvl)")
    ap.add_argument("--scenes", required=True, help="scene files or directories for the RFT steps")
    ap.add_argument("--epochs", type=int, default=1)
    ap.add_argument("--rft-steps", type=int, default=2)
    a = ap.parse_args()
    torch.manual_seed(0)
    policy = ToyPolicy()
    opt = torch.optim.Adam(policy.parameters(), lr=1e-2)
    for e in range(a.epochs):
        print(f"SFT epoch {e}: {sft_epoch(policy, opt, a.shards, 16)} samples")
    scenes = cfgen.load_scenes(a.scenes)
    for s in range(a.rft_steps):
        mean_reward, executed = rft_step(policy, opt, scenes)
        print(f"RFT step {s}: mean reward {mean_reward:.3f}, {executed} sampled motions executed")


if __name__ == "__main__":
    main()
