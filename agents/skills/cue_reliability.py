"""How often each tutor's cues name the right referent: Dawid & Skene over trips.

The model: on each trip (the steps between two changes of what the robot holds) a tutor
aims its rays at one referent -- the right one ``R`` with probability ``rho_i``, else one of
the other ``m - 1`` referents in view alike (as the human tutor model does,
:mod:`tutors.human`, ``wrong_referent_rate = 1 - rho_i``). Each ray is off its referent by
its channel's noise (a half-normal in the angle) or, with probability 0.1, aimed elsewhere
(guiding ahead, a slip): ``f_i(k)``, the likelihood of tutor ``i``'s rays of the trip if it
aimed at ``k``, is a product over its rays, and

    P(rays_i | R) = rho_i f_i(R) + (1 - rho_i) mean_{k != R} f_i(k).

``R`` is hidden, as the right answer is in Dawid & Skene's EM for labels (1979, the one-coin
form; :mod:`agents.skills.trust` does the same for feedback): the posterior of ``R`` on a
trip is proportional to the product over tutors, restricted by what the trip's outcome
says -- a trip that proved right: ``R`` is what the robot took or left; one that proved
wrong: ``R`` is not that; a trip never judged (its episode ended before anything paid):
any referent in view. The M step sets ``rho_i`` to the mean responsibility that tutor ``i``
aimed at ``R`` (a Beta(1, 1) mean).

Why the unjudged trips and the agreement: a tutor who names a wrong referent leads the
robot astray, and a trip that never pays is never judged, so the judged trips keep its
right cues (0.83 read for a true 0.5 with judged trips alone, runs in two_rooms). Agreement
with the other tutors on every trip does not depend on the outcome. Why not the old counts,
"the latest ray passed within 0.25 rad of what the robot took": they censor a noisy tutor's
right rays (0.65-0.83 read for a tutor always right with 0.3 rad pointing), and counting a
wrong trip's ray that missed what was taken as right read the misleading tutor right
0.51-0.88 of the time. A trip whose rays cannot tell the referents apart (a tutor far away,
referents in a line: ``f`` alike for all) moves nothing.

The outcome is assumed independent of where a tutor aimed given the right referent, which
it is not while the robot follows the cues; agreement on every trip, judged or not, offsets
that in part.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["CueReliability", "rays_loglik"]

#: the chance a ray is aimed at the tutor's referent at all (else uniform in angle)
AIMED = 0.9
#: the least angular noise a ray is read with (rad): a grid's rays are not sharper than this
SIGMA_FLOOR = 0.01
#: EM stops when no estimate moves more than this, or after ``iterations``
TOL = 1e-6


def rays_loglik(rays: list[tuple[np.ndarray, bool]], point_noise: float, gaze_noise: float):
    """``(n_referents,)`` log-likelihood of a trip's ``rays`` (angles to every referent, NaN
    where unseen; whether pointing) if aimed at each referent, and which referents were seen;
    None without a ray."""
    if not rays:
        return None
    angles = np.array([a for a, _ in rays])  # (rays, referents)
    # a noise of 0 (an exact tutor, allowed by the parameters) would make the density 0/0
    sigma = np.array([point_noise if pointing else gaze_noise for _, pointing in rays])[:, None]
    sigma = np.maximum(sigma, SIGMA_FLOOR)
    seen = np.isfinite(angles)
    theta = np.where(seen, angles, 0.0)
    density = math.sqrt(2.0 / math.pi) / sigma * np.exp(-0.5 * (theta / sigma) ** 2)
    # an unseen referent: the ray says nothing about it (uniform), as in the cue posterior
    ll = np.where(seen, np.log(AIMED * density + (1.0 - AIMED) / math.pi), -math.log(math.pi))
    return ll.sum(axis=0), seen.any(axis=0)


class CueReliability:
    """Each of ``n`` tutors' right-referent rate ``rho_i`` (see the module docstring)."""

    def __init__(self, n: int, iterations: int = 500) -> None:
        self.n = n
        self.iterations = iterations
        #: per trip: ((n, m) log f of each tutor's rays per referent, 0 without rays;
        #: (n,) which tutors showed rays; (m,) the referents in view; (m,) where R may be)
        self.trips: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        self._judged = np.zeros(n, int)
        self._fit: tuple[int, np.ndarray] = (-1, np.full(n, 0.5))
        # EM's arrays, one row per trip, filled as trips come (rebuilding them from the list
        # at every refit was 84% of a refit's time at 1,159 trips): each tutor's ray
        # densities scaled to a maximum of 1, who showed rays, what was in view, where R may
        # be; rows past the trips so far are spare capacity
        self._f = np.zeros((0, n, 0))
        self._shown = np.zeros((0, n), bool)
        self._seen = np.zeros((0, 0), bool)
        self._allowed = np.zeros((0, 0), bool)

    def add(self, rays: list, here, right: bool | None) -> None:
        """A trip: per tutor ``rays_loglik``'s ``(loglik, seen)`` or None; ``here`` the
        referents where it ended; ``right`` its verdict (None: never judged)."""
        shown = np.array([r is not None for r in rays])
        if not shown.any():
            return
        m = len(next(r for r in rays if r is not None)[0])
        ll = np.zeros((self.n, m))
        seen = np.zeros(m, bool)
        for i, r in enumerate(rays):
            if r is not None:
                ll[i], seen = r[0], seen | r[1]
        at = np.zeros(m, bool)
        at[list(here)] = True
        allowed = seen if right is None else (seen & at if right else seen & ~at)
        if seen.sum() < 2 or not allowed.any():
            return  # one referent in view, or an outcome about none in view: nothing to tell
        if right is None and shown.sum() < 2:
            # never judged and no second tutor to agree with: the trip says nothing about
            # rho (its responsibility is rho itself), so it neither moves the estimate nor
            # counts toward min_cues (one tutor's rays were dropped after 5 such trips)
            return
        self.trips.append((ll, shown, seen, allowed))
        self._store(len(self.trips) - 1, ll, shown, seen, allowed)
        self._judged += shown

    def _store(self, t: int, ll: np.ndarray, shown, seen, allowed) -> None:
        """Trip ``t``'s row of EM's arrays (grown, by doubling, to hold it)."""
        k = ll.shape[1]
        rows, m = self._f.shape[0], self._f.shape[2]
        if t >= rows or k > m:
            rows, m = max(rows, 2 * t, 16), max(m, k)
            f, sh, se, al = (
                np.zeros((rows, self.n, m)),
                np.zeros((rows, self.n), bool),
                np.zeros((rows, m), bool),
                np.zeros((rows, m), bool),
            )
            used, width = t, self._f.shape[2]
            f[:used, :, :width] = self._f[:used]
            sh[:used] = self._shown[:used]
            se[:used, :width], al[:used, :width] = self._seen[:used], self._allowed[:used]
            self._f, self._shown, self._seen, self._allowed = f, sh, se, al
        z = np.where(seen, ll, -np.inf)
        self._f[t, :, :k] = np.exp(z - z.max(axis=1, keepdims=True))
        self._shown[t], self._seen[t, :k], self._allowed[t, :k] = shown, seen, allowed

    def judged(self, tutor: int) -> int:
        """Trips with ``tutor``'s rays counted so far."""
        return int(self._judged[tutor])

    def rho(self) -> np.ndarray:
        """``(n,)`` the EM estimates (0.5 before any trip); refitted when trips came."""
        if self._fit[0] == len(self.trips):
            return self._fit[1].copy()
        rho = np.full(self.n, 0.5)
        if self.trips:
            rho = self._em()
        self._fit = (len(self.trips), rho)
        return rho.copy()

    def _em(self) -> np.ndarray:
        T = len(self.trips)
        f = self._f[:T].copy()
        shown, seen, allowed = self._shown[:T], self._seen[:T], self._allowed[:T]
        f *= seen[:, None, :]
        total = f.sum(axis=2, keepdims=True)  # (T, n, 1)
        others = np.maximum(seen.sum(axis=1) - 1, 1)[:, None, None]
        # from the last fit (0.8 before any): a few trips more move it little, so EM, run
        # to convergence, takes few iterations
        rho = self._fit[1].copy() if self._fit[0] > 0 else np.full(self.n, 0.8)
        for _ in range(self.iterations):
            before = rho
            r = rho[None, :, None]
            aimed = r * f
            g = aimed + (1.0 - r) * (total - f) / others  # P(rays_i | R = k), (T, n, m)
            g = np.where(shown[:, :, None], g, 1.0)  # no rays: no evidence about R
            log_post = np.log(np.maximum(g, 1e-300)).sum(axis=1)  # (T, m)
            log_post = np.where(allowed, log_post, -np.inf)
            post = np.exp(log_post - log_post.max(axis=1, keepdims=True))
            post /= post.sum(axis=1, keepdims=True)
            q = (post[:, None, :] * aimed / np.maximum(g, 1e-300)).sum(axis=2)  # (T, n)
            rho = ((q * shown).sum(axis=0) + 1.0) / (shown.sum(axis=0) + 2.0)
            if np.max(np.abs(rho - before)) < TOL:
                break
        return rho
