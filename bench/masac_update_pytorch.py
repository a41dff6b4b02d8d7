#!/usr/bin/env python3
"""The MASAC update of rl/masac.cpp written in Python with PyTorch, for the speed comparison
of bench/rl_update_bench.cpp (same shapes: 3 agents, 22 observations, batch 256, shared actor,
twin critics; one thread, as the C++ side uses per half-update).

Run with Debian's interpreter and torch:  /usr/bin/python3 bench/masac_update_pytorch.py
"""
import math
import sys
import time

import torch
import torch.nn as nn
import torch.nn.functional as F

AGENTS, OBS, BATCH = 3, 22, 256


def mlp(inp, width, out):
    return nn.Sequential(nn.Linear(inp, width), nn.ReLU(), nn.Linear(width, width), nn.ReLU(),
                         nn.Linear(width, out))


class Actor(nn.Module):
    def __init__(self, width):
        super().__init__()
        self.net = mlp(OBS + AGENTS, width, 2)
        self.register_buffer("eye", torch.eye(AGENTS))

    def sample(self, obs, noise):
        idx = self.eye.unsqueeze(0).expand(obs.shape[0], AGENTS, AGENTS)
        out = self.net(torch.cat([obs, idx], -1))
        mean, log_std = out[..., :1], out[..., 1:].clamp(-5, 2)
        z = mean + log_std.exp() * noise
        lp = (-0.5 * ((z - mean) / log_std.exp()) ** 2 - log_std - 0.5 * math.log(2 * math.pi)
              - 2 * (math.log(2) - z - F.softplus(-2 * z))).sum(-1)
        return torch.tanh(z), lp


class Critic(nn.Module):
    def __init__(self, width):
        super().__init__()
        self.net = mlp(AGENTS * (OBS + 1), width, 1)

    def forward(self, obs, act):
        b = obs.shape[0]
        return self.net(torch.cat([obs.reshape(b, -1), act.reshape(b, -1)], -1))


def bench(width, seconds=3.0):
    torch.manual_seed(1)
    actor, q1, q2 = Actor(width), Critic(width), Critic(width)
    q1t, q2t = Critic(width), Critic(width)
    q1t.load_state_dict(q1.state_dict())
    q2t.load_state_dict(q2.state_dict())
    for p in list(q1t.parameters()) + list(q2t.parameters()):
        p.requires_grad_(False)
    log_alpha = torch.zeros(AGENTS, requires_grad=True)
    aopt = torch.optim.Adam(actor.parameters(), 3e-4)
    copt = torch.optim.Adam(list(q1.parameters()) + list(q2.parameters()), 3e-4)
    alopt = torch.optim.Adam([log_alpha], 3e-4)
    data = [torch.rand(4096, AGENTS, OBS), torch.rand(4096, AGENTS, 1) * 2 - 1,
            -torch.rand(4096, 1), torch.rand(4096, AGENTS, OBS), torch.zeros(4096, 1)]

    def update():
        idx = torch.randint(0, 4096, (BATCH,))
        o, a, r, o2, d = (x[idx] for x in data)
        alpha = log_alpha.exp().detach()
        with torch.no_grad():
            a2, lp2 = actor.sample(o2, torch.randn(BATCH, AGENTS, 1))
            y = r + 0.99 * (1 - d) * (torch.min(q1t(o2, a2), q2t(o2, a2)) -
                                      (lp2 * alpha).sum(-1, keepdim=True))
        closs = F.mse_loss(q1(o, a), y) + F.mse_loss(q2(o, a), y)
        copt.zero_grad()
        closs.backward()
        copt.step()
        an, lp = actor.sample(o, torch.randn(BATCH, AGENTS, 1))
        aloss = ((lp * alpha).sum(-1, keepdim=True) - torch.min(q1(o, an), q2(o, an))).mean()
        aopt.zero_grad()
        aloss.backward()
        aopt.step()
        alloss = -(log_alpha * (lp.detach() - 1.0)).mean(0).sum()
        alopt.zero_grad()
        alloss.backward()
        alopt.step()
        with torch.no_grad():
            for t, s in ((q1t, q1), (q2t, q2)):
                for pt, ps in zip(t.parameters(), s.parameters()):
                    pt.mul_(0.995).add_(ps, alpha=0.005)

    for _ in range(5):
        update()
    n, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        update()
        n += 1
    return n / (time.perf_counter() - start)


if __name__ == "__main__":
    torch.set_num_threads(1)
    print(f"torch {torch.__version__}, threads {torch.get_num_threads()}")
    for width in (64, 256):
        print(f"width {width}: {bench(width):.1f} updates/s")
    sys.exit(0)
