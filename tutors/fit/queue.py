"""The exact likelihood of delayed feedback: a forward-backward pass over the tutor's queue.

The human tutor (:class:`tutors.human.HumanTutor`) decides at each judged step whether to
label the action, draws a reaction delay ``d`` and queues the label; each step it says
the *first label in its queue that is due* (at most one). What was said when is in the
log, what was decided when is not: several decision paths explain the same sayings. The
hidden state is the queue: an ordered tuple of pending labels, each with the steps it
still waits and the sign of the judgement it is about (known from the log, so it is not
a branch). A label's value is weighed when it is said: given that a label is given, its
value depends only on C, the positive bias and the judgement (attention cancels), so the
value need not be part of the state.

Pruning keeps the states few: a step with nothing said has nothing due; a label due
before the episode ends is said by then (one saying each) unless every step up to the
end says something; a lapse (a saying no label explains, probability :data:`LAPSE`) is
considered only where no queue explains the saying.

:func:`build_lattice` enumerates the states once (they depend only on the data); each
likelihood evaluation is then a few numpy operations per step, all episodes at once.

Per transition: ``push`` (a label decided, with ``delay``), ``pop`` (0 nothing said from
the queue, else 1 + 2 * (judgement > 0) + (value said > 0)), ``lapse``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tutors.fit.data import FeedbackData

__all__ = ["LAPSE", "Lattice", "build_lattice"]

#: probability of a saying that no queued label explains
LAPSE = 1e-4


@dataclass
class Lattice:
    """Per layer (step index within an episode) the transitions of every episode at once."""

    layers: list[dict[str, np.ndarray]]  # src, dst, push, delay, pop, lapse, row
    n_states: list[int]
    state_episode: list[np.ndarray]
    ended: list[np.ndarray]
    n_episodes: int
    max_delay: int

    def weights(self, layer: dict[str, np.ndarray], w_push, w_none, w_pop, pmf) -> np.ndarray:
        """``w_push[row]``/``w_none[row]``: probability of deciding a label / nothing;
        ``w_pop[pop]``: probability of the value said given the judgement; ``pmf``: delays."""
        row = layer["row"]
        w = np.where(layer["push"], w_push[row] * pmf[layer["delay"]], w_none[row])
        w = w * w_pop[layer["pop"]]
        return np.where(layer["lapse"], w * LAPSE, w)

    def run(self, w_push, w_none, w_pop, pmf, *, backward: bool = False):
        """Log-likelihood, and with ``backward`` the posterior of every transition per layer."""
        loglik = 0.0
        alpha = [np.ones(self.n_states[0])]
        scale, weights = [], []
        for k, layer in enumerate(self.layers):
            w = self.weights(layer, w_push, w_none, w_pop, pmf)
            weights.append(w)
            nxt = np.bincount(layer["dst"], alpha[k][layer["src"]] * w, self.n_states[k + 1])
            ep = self.state_episode[k + 1]
            c = np.bincount(ep, nxt, self.n_episodes)
            c = np.where(c > 0, c, 1.0)
            loglik += float(np.log(c).sum())
            alpha.append(nxt / c[ep])
            scale.append(c)
        if not backward:
            return loglik, None
        beta = np.ones(self.n_states[-1])
        posts: list[np.ndarray] = [np.zeros(0)] * len(self.layers)
        for k in range(len(self.layers) - 1, -1, -1):
            layer = self.layers[k]
            ep_next = self.state_episode[k + 1]
            contrib = weights[k] * beta[layer["dst"]] / scale[k][ep_next[layer["dst"]]]
            posts[k] = alpha[k][layer["src"]] * contrib
            prev = np.bincount(layer["src"], contrib, self.n_states[k])
            beta = np.where(self.ended[k], 1.0, prev)
        return loglik, posts


def _hall_ok(
    state: tuple[int, ...], now: int, end: int, suffix: np.ndarray, full: np.ndarray
) -> bool:
    """Can the pending labels still be said? ``suffix[x]``: sayings in ``[x, end)``;
    ``full[x]``: every step of ``[x, end)`` says something (then a label may be lost).
    Hall's condition: the labels due from ``x`` on need as many sayings from ``x`` on."""
    if len(state) == 1:  # the common case, without sorting
        x = now + (state[0] >> 1)
        return x >= end or suffix[x] >= 1 or full[x]
    due = sorted(now + (c >> 1) for c in state if now + (c >> 1) < end)
    m = len(due)
    for j, x in enumerate(due):  # labels due at x or later: m - j
        if m - j > suffix[x] and not full[x]:
            return False
    return True


def build_lattice(
    data: FeedbackData, max_delay: int, min_delay: int = 0, max_queue: int = 8
) -> Lattice:
    """Every queue state that can explain each episode's sayings, with reaction delays in
    ``min_delay..max_delay`` (the states grow fast with the width of that range)."""
    episodes = np.unique(data.episode)
    starts = np.searchsorted(data.episode, episodes)
    ends = np.append(starts[1:], len(data.episode))
    n_layers = int((ends - starts).max())
    per_episode = []  # (states per layer, transitions per layer)
    for a, b in zip(starts, ends, strict=True):
        said_all = data.said[a:b]
        n = b - a
        nonzero = (said_all != 0).astype(int)
        # plain lists: indexed from Python in the inner loop
        suffix = np.append(np.cumsum(nonzero[::-1])[::-1], 0).tolist()
        full = np.append(np.cumprod(nonzero[::-1])[::-1].astype(bool), True).tolist()
        layers = [{(): 0}]
        trans = []
        judged_all, said_list = data.judged[a:b].tolist(), said_all.tolist()
        for t in range(n):
            row = a + t
            judged, said = judged_all[t], said_list[t]
            pushes = [(None, -1)]
            if judged:
                bit = 1 if judged > 0 else 0
                pushes += [(2 * d + bit, d) for d in range(min_delay, max_delay + 1)]
            nxt: dict[tuple[int, ...], int] = {}
            out = []
            for lapse in (False, True):
                if lapse and (out or not said):
                    break
                for state, i in layers[-1].items():
                    for push, d in pushes:
                        if push is not None and len(state) >= max_queue:
                            continue
                        queue = state if push is None else (*state, push)
                        pop = 0
                        if not lapse:
                            ready = next((k for k, c in enumerate(queue) if c < 2), -1)
                            if (ready < 0) != (said == 0):
                                continue
                            if ready >= 0:
                                pop = 1 + 2 * (queue[ready] & 1) + (said > 0)
                                queue = queue[:ready] + queue[ready + 1 :]
                        new = tuple(c - 2 if c >= 2 else c for c in queue)
                        if new and not _hall_ok(new, t + 1, n, suffix, full):
                            continue
                        j = nxt.setdefault(new, len(nxt))
                        out.append((i, j, push is not None, max(d, 0), pop, lapse, row))
            layers.append(nxt)
            trans.append(out)
        per_episode.append((layers, trans))
    n_states, state_episode, ended, offsets = [], [], [], []
    for k in range(n_layers + 1):
        count, eps, off = 0, [], []
        for e, (layers, _) in enumerate(per_episode):
            off.append(count)
            m = len(layers[k]) if k < len(layers) else 0
            count += m
            eps.extend([e] * m)
        n_states.append(count)
        state_episode.append(np.asarray(eps, int))
        ended.append(np.asarray([(ends[e] - starts[e]) <= k for e in eps], bool))
        offsets.append(off)
    cols = ("src", "dst", "push", "delay", "pop", "lapse", "row")
    layers_out = []
    for k in range(n_layers):
        rows = []
        for e, (_, trans) in enumerate(per_episode):
            if k < len(trans):
                o0, o1 = offsets[k][e], offsets[k + 1][e]
                rows.extend((o0 + i, o1 + j, p, d, q, lp, r) for i, j, p, d, q, lp, r in trans[k])
        arr = np.asarray(rows, dtype=np.int64).reshape(-1, len(cols))
        layer = {c: arr[:, m] for m, c in enumerate(cols)}
        layer["push"] = layer["push"].astype(bool)
        layer["lapse"] = layer["lapse"].astype(bool)
        layers_out.append(layer)
    return Lattice(layers_out, n_states, state_episode, ended, len(episodes), max_delay)
