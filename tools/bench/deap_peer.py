#!/usr/bin/python3
"""DEAP + NumPy peer of shoal's elite GA growing a follow controller.

`shoal bench ga` runs this script to time a Python peer side by side with the
C++ code. It mirrors, in structure, common/ga/elite_ga.cc (elite GA with
one-point crossover per chromosome and per-gene mutation) and
common/train/sim_task.cc (the follow task: a 2-4-2 network follower chasing a
leader on a random autopilot, scored by the mean centre-to-centre distance,
lower is better). Random streams do not match the C++ ones.

The population, toolbox, elite selection (tools.selBest), crossover
(tools.cxOnePoint) and transfer-gene mutation (tools.mutUniformInt) are DEAP's;
the fitness is vectorised with NumPy: every generation the 2-robot simulations
of all individuals are stepped together as arrays.

Prints one JSON object on stdout; the last line is what the caller parses.
Must be run with /usr/bin/python3 (Debian's python3-deap).
"""
import argparse
import json
import math
import random
import sys
import time

import numpy as np
import deap
from deap import base, creator, tools

N_IN, N_HID, N_OUT = 2, 4, 2
N_W = N_IN * N_HID + N_HID * N_OUT  # 16 weights, then N_HID transfer genes
DT, TOP_SPEED, MAX_TURN = 0.02, 1.8, math.pi * 0.02
EAR_R, EAR_ANGLE, NEAR2 = 0.5, math.pi / 4, 0.1 ** 2  # ear offset m, ear angle, near field^2
AMBIENT, SPEED_GAIN = 1.0, 0.5
ELITE_FRACTION, MUT_RATE, MUT_MAG = 0.2, 0.3, 0.5


def wrap(a):
    """Wrap angles to (-pi, pi]."""
    return np.pi - np.remainder(np.pi - a, 2.0 * np.pi)


def clip(a, lo, hi):
    # np.clip has a slow Python-level wrapper in NumPy 1.x; two ufuncs are much cheaper.
    return np.minimum(np.maximum(a, lo), hi)


def evaluate_population(pop, steps, rng):
    """Mean follow distance of every individual, each on its own fresh random test.

    Robot state is held as (2, n) arrays, row 0 the leaders and row 1 the followers.
    """
    n = len(pop)
    genome = np.asarray(pop, dtype=float)
    w1 = genome[:, :N_IN * N_HID].reshape(n, N_HID, N_IN)
    w2 = genome[:, N_IN * N_HID:N_W].reshape(n, N_OUT, N_HID)
    w1a, w1b = w1[:, :, 0], w1[:, :, 1]
    tf = genome[:, N_W:].astype(int)
    disc, sig = tf == 0, tf == 2

    lh = rng.uniform(-np.pi, np.pi, n)                   # leader at (0, 0), at rest
    head = np.stack([lh, wrap(lh + rng.uniform(-np.pi / 4, np.pi / 4, n))])
    px = np.stack([np.zeros(n), -np.cos(lh)])            # follower 1 m behind
    py = np.stack([np.zeros(n), -np.sin(lh)])
    cos_h, sin_h = np.cos(head), np.sin(head)
    turn, speed = np.zeros((2, n)), np.zeros((2, n))
    hold = np.zeros(n, dtype=int)
    t_speed, t_head = np.zeros(n), np.zeros(n)
    ce, se = math.cos(EAR_ANGLE) * EAR_R, math.sin(EAR_ANGLE) * EAR_R
    total = np.zeros(n)
    for _step in range(steps):
        # Leader autopilot, from the leader's state before the step.
        due = hold <= 0
        k = int(np.count_nonzero(due))
        if k:
            t_speed[due] = TOP_SPEED * rng.uniform(0.2, 0.8, k)
            t_head[due] = wrap(head[0, due] + rng.uniform(-np.pi / 2, np.pi / 2, k))
            hold[due] = np.maximum(1, np.floor(rng.uniform(0.5, 2.0, k) / DT + 0.5)).astype(int)
        hold -= 1
        turn[0] = clip(wrap(t_head - head[0]), -MAX_TURN, MAX_TURN)
        # Follower hears the leader (before the step) and runs its network.
        vol = AMBIENT + SPEED_GAIN * speed[0]            # the leader's speed before the step
        c, s = cos_h[1], sin_h[1]
        dx, dy = px[1] - px[0], py[1] - py[0]
        cc, ss, sc, cs = c * ce, s * se, s * ce, c * se
        lxe, lye = dx + cc - ss, dy + sc + cs
        rxe, rye = dx + cc + ss, dy + sc - cs
        x0 = clip(vol / np.maximum(lxe * lxe + lye * lye, NEAR2), 0.0, 4.0)[:, None]
        x1 = clip(vol / np.maximum(rxe * rxe + rye * rye, NEAR2), 0.0, 4.0)[:, None]
        a = w1a * x0 + w1b * x1
        h = np.where(disc, np.where(a > 0, 1.0, -1.0), np.where(sig, 1.0 / (1.0 + np.exp(-a)), a))
        y = clip(np.einsum("noj,nj->no", w2, h), -1.0, 1.0)
        turn[1] = y[:, 0] * MAX_TURN                     # |y| <= 1: within the turn limit
        speed[1] = (y[:, 1] + 1.0) * (0.5 * TOP_SPEED)   # within [0, top speed]
        # Both move.
        speed[0] = t_speed                               # already within [0, top speed]
        head = wrap(head + turn)
        cos_h, sin_h = np.cos(head), np.sin(head)
        step = speed * DT
        px += step * cos_h
        py += step * sin_h
        total += np.hypot(px[0] - px[1], py[0] - py[1])
    return total / steps


def mutate_weights(weights, indpb, mag):
    for i in range(len(weights)):
        if random.random() < indpb:
            weights[i] = min(1.0, max(-1.0, weights[i] + random.uniform(-mag, mag)))
    return weights,


def one_point(a, b):
    """Child with a's genes before a cut uniform in 0..len and b's from it on.

    tools.cxOnePoint cuts uniformly in 1..len-1; the two end cuts (a pure copy
    of one parent), each with probability 1/(len+1), are added around it.
    """
    n = len(a)
    r = random.randrange(n + 1)
    if r == 0:
        return list(b)
    if r == n or n < 2:
        return list(a)
    child, other = list(a), list(b)
    tools.cxOnePoint(child, other)
    return child


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--population", type=int, default=50)
    ap.add_argument("--generations", type=int, default=200)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--verbose", action="store_true", help="per-generation best/mean on stderr")
    args = ap.parse_args()
    n, gens, steps = args.population, args.generations, args.steps
    if n < 2 or gens < 1 or steps < 1:
        ap.error("expected population >= 2, generations >= 1, steps >= 1")
    elite = min(max(int(math.floor(ELITE_FRACTION * n + 0.5)), 1), n - 1)

    t0 = time.perf_counter()
    random.seed(args.seed)
    rng = np.random.default_rng(args.seed)
    creator.create("FitnessMin", base.Fitness, weights=(-1.0,))
    creator.create("Individual", list, fitness=creator.FitnessMin)
    tb = base.Toolbox()
    tb.register("weight", random.uniform, -1.0, 1.0)
    tb.register("gene", random.randint, 0, 2)
    tb.register("individual", lambda: creator.Individual(
        [tb.weight() for _ in range(N_W)] + [tb.gene() for _ in range(N_HID)]))
    tb.register("population", tools.initRepeat, list, tb.individual)
    tb.register("select", tools.selBest)
    tb.register("mate", one_point)
    tb.register("mutate_weights", mutate_weights, indpb=MUT_RATE, mag=MUT_MAG)
    tb.register("mutate_genes", tools.mutUniformInt, low=0, up=2, indpb=MUT_RATE)

    pop = tb.population(n)
    best = mean = first_best = float("nan")
    evaluations = 0
    for g in range(gens):
        scores = evaluate_population(pop, steps, rng)
        evaluations += n
        for ind, s in zip(pop, scores):
            ind.fitness.values = (float(s) if math.isfinite(s) else math.inf,)
        best, mean = float(scores.min()), float(scores.mean())
        if g == 0:
            first_best = best
        if args.verbose:
            print(f"gen {g:4d}  best {best:.4f}  mean {mean:.4f}", file=sys.stderr)
        if g + 1 == gens:
            break
        parents = tb.select(pop, elite)
        nxt = [tb.clone(p) for p in parents]
        while len(nxt) < n:
            a, b = random.sample(parents, 2) if elite > 1 else (parents[0], parents[0])
            weights = tb.mate(a[:N_W], b[:N_W])
            genes = tb.mate(a[N_W:], b[N_W:])
            tb.mutate_weights(weights)
            tb.mutate_genes(genes)
            nxt.append(creator.Individual(weights + genes))
        pop = nxt
    wall = time.perf_counter() - t0

    print(json.dumps({
        "implementation": f"DEAP {deap.__version__} + NumPy {np.__version__}",
        "population": n, "generations": gens, "steps": steps, "elite": elite,
        "seed": args.seed, "evaluations": evaluations,
        "wall_seconds": wall, "first_best": first_best, "final_best": best, "final_mean": mean,
    }))
    return 0


if __name__ == "__main__":
    sys.exit(main())
