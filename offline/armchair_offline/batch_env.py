"""The human MDP of docs/FORMATS.md, batched in torch tensors.

B environments are stepped at once with tensor operations (no Python loop over
environments). Each environment has the fixed layout (obstacles, terminal F) and its own
targets (up to ``k_max``), start cell, position, remaining-target mask and step counter.

Conventions (the same as the C core and ``mdp.py``):
- flat cell index ``i = r * 7 + c``; actions 0 north (r+1), 1 south (r-1), 2 west (c-1),
  3 east (c+1), 4 collect;
- observation: float32 ``[B, 5, 7, 7]``, channel first, index ``[b, ch, r, c]`` with
  channels 0 pos, 1 A (remaining), 2 B (remaining), 3 obstacles, 4 terminal. It is built by
  scattering into flat ``[B, 5, 49]`` and viewing as ``[B, 5, 7, 7]`` (row-major flat index
  r*7+c, so the view *is* [r][c]; test_batch_env checks it against mdp.features).

Rewards follow FORMATS.md "The human MDP" step by step: R_M every step, R_C more for a move
into a wall or obstacle (the human stays), R_A / R_B for collecting a remaining target
(lowest index if several), episode ends on reaching F (terminal) or, if not, at
``t >= max_steps`` with R_F (time limit).

Time limit (MORAL pitfall 4): the five maps do not contain t, so R_F at the limit is not a
function of the observed state. The policy must stay a function of the five maps (the C
tables are indexed by cell and remaining set), so we keep the paper's MDP as it is, and
``step`` reports the time-limit end separately (``truncated``) from the arrival at F
(``terminal``), and exposes ``t`` so a learner may give it to its critic only (see
ppo.py: the critic gets the steps left, the actor does not).

Auto-reset: ``step`` returns the next observation of each environment *before* any reset
(``obs_next``, needed for the arrival transition and for bootstrapping) and then resets
the finished environments in place; ``self.obs()`` afterwards is the first observation of
the new episodes.
"""
from __future__ import annotations

import torch

GRID = 7
N_CELLS = 49
N_ACTIONS = 5
N_CHANNELS = 5
# Fixed layout of DESIGN.md: obstacles (c, r) and terminal F.
FIXED_OBSTACLES = ((2, 1), (2, 2), (4, 4), (4, 5))
FIXED_TERMINAL = (6, 6)

DEFAULT_REWARDS = dict(reward_a=0.5, reward_b=1.0, reward_collision=-1.0, reward_move=-0.1,
                       reward_fail=-20.0)

_DR = torch.tensor([1, -1, 0, 0, 0])
_DC = torch.tensor([0, 0, -1, 1, 0])


class Layout:
    """Obstacles and terminal (the part shared by all environments of a batch)."""

    def __init__(self, obstacles=FIXED_OBSTACLES, terminal=FIXED_TERMINAL):
        self.obstacle = torch.zeros(N_CELLS, dtype=torch.bool)
        for c, r in obstacles:
            self.obstacle[r * GRID + c] = True
        self.terminal = int(terminal[1] * GRID + terminal[0])
        # Candidate cells of Appendix A: not an obstacle, not F, ascending flat index.
        self.cand = torch.tensor([i for i in range(N_CELLS)
                                  if not self.obstacle[i] and i != self.terminal])

    @classmethod
    def from_obstacle_grid(cls, obstacle_rc, terminal_cr):
        obs = [(c, r) for r in range(GRID) for c in range(GRID) if obstacle_rc[r][c]]
        return cls(obs, terminal_cr)


def _next_cell_table(layout: Layout) -> torch.Tensor:
    """[49, 5] successor cell of each (cell, action) and [49, 5] blocked flag."""
    nxt = torch.zeros(N_CELLS, N_ACTIONS, dtype=torch.long)
    blk = torch.zeros(N_CELLS, N_ACTIONS, dtype=torch.bool)
    for i in range(N_CELLS):
        r, c = divmod(i, GRID)
        for a in range(N_ACTIONS):
            rr, cc = r + int(_DR[a]), c + int(_DC[a])
            if a == 4:
                nxt[i, a] = i
            elif 0 <= rr < GRID and 0 <= cc < GRID and not layout.obstacle[rr * GRID + cc]:
                nxt[i, a] = rr * GRID + cc
            else:
                nxt[i, a] = i
                blk[i, a] = True
    return nxt, blk


class BatchEnv:
    """B environments of the human MDP, stepped together.

    Environments are either drawn at random (Appendix A, vectorized draws from a seeded
    ``torch.Generator``; ``random_reset=True``), or set explicitly with ``set_envs`` (then an
    environment that ends is reset to its own start and targets, unless a queue of
    environments was given with ``set_env_queue``).
    """

    def __init__(self, n: int, seed: int = 0, layout: Layout | None = None, k_max: int = 4,
                 max_steps: int = 30, rewards: dict | None = None, n_targets_max: int = 4):
        self.n = n
        self.layout = layout or Layout()
        self.k_max = k_max
        self.n_targets_max = min(n_targets_max, k_max)
        self.max_steps = max_steps
        rw = dict(DEFAULT_REWARDS)
        rw.update(rewards or {})
        self.r_a, self.r_b = float(rw["reward_a"]), float(rw["reward_b"])
        self.r_c, self.r_m, self.r_f = (float(rw["reward_collision"]), float(rw["reward_move"]),
                                        float(rw["reward_fail"]))
        self.gen = torch.Generator().manual_seed(int(seed))
        self.nxt, self.blk = _next_cell_table(self.layout)
        self.ar = torch.arange(n)
        self.bits = 1 << torch.arange(k_max)
        self.static = torch.zeros(N_CHANNELS, N_CELLS)
        self.static[3] = self.layout.obstacle.float()
        self.static[4, self.layout.terminal] = 1.0
        self.tgt_cell = torch.full((n, k_max), -1, dtype=torch.long)
        self.tgt_type = torch.zeros((n, k_max), dtype=torch.long)
        self.n_t = torch.zeros(n, dtype=torch.long)
        self.start = torch.zeros(n, dtype=torch.long)
        self.pos = torch.zeros(n, dtype=torch.long)
        self.rem = torch.zeros(n, dtype=torch.long)
        self.t = torch.zeros(n, dtype=torch.long)
        self.queue = None  # optional list of environments to reset into (evaluation)
        self.queue_next = 0
        self.active = torch.ones(n, dtype=torch.bool)  # False when a queue ran out
        self.random_reset = True
        self._draw(torch.ones(n, dtype=torch.bool))

    # ---- environments ---------------------------------------------------------------
    def _draw(self, mask: torch.Tensor):
        """Draw new random environments (Appendix A) for the environments in mask."""
        idx = mask.nonzero().flatten()
        m = len(idx)
        if m == 0:
            return
        g = self.gen
        n_t = torch.randint(0, self.n_targets_max + 1, (m,), generator=g)
        n_b = (torch.rand(m, generator=g) * (n_t + 1).float()).long().clamp(max=n_t)
        n_a = n_t - n_b
        perm = torch.rand(m, len(self.layout.cand), generator=g).argsort(dim=1)
        cells = self.layout.cand[perm[:, : self.k_max + 1]]  # distinct cells
        k = torch.arange(self.k_max)
        has = k[None, :] < n_t[:, None]
        self.tgt_cell[idx] = torch.where(has, cells[:, : self.k_max], torch.full_like(
            cells[:, : self.k_max], -1))
        self.tgt_type[idx] = (k[None, :] >= n_a[:, None]).long() * has.long()
        self.n_t[idx] = n_t
        # Start: uniform among the candidate cells that are not targets = cells[n_t].
        self.start[idx] = cells.gather(1, n_t[:, None]).squeeze(1)
        self._reset_idx(idx)

    def _reset_idx(self, idx):
        self.pos[idx] = self.start[idx]
        self.rem[idx] = (1 << self.n_t[idx]) - 1
        self.t[idx] = 0

    def set_envs(self, envs, reset_to_self: bool = True):
        """Set every environment explicitly. envs: list (length n) of (targets, start) with
        targets = [(type 0/1, flat cell), ...] and start a flat cell."""
        assert len(envs) == self.n
        for b, (targets, start) in enumerate(envs):
            assert len(targets) <= self.k_max
            self.tgt_cell[b] = -1
            self.tgt_type[b] = 0
            for e, (ty, cell) in enumerate(targets):
                self.tgt_type[b, e] = int(ty)
                self.tgt_cell[b, e] = int(cell)
            self.n_t[b] = len(targets)
            self.start[b] = int(start)
        self._reset_idx(self.ar)
        self.random_reset = not reset_to_self
        self.active[:] = True

    def set_env_queue(self, envs):
        """Run through a list of environments (each once): the first n are set now, each
        finished environment takes the next one; when the list is exhausted finished
        environments become inactive (their steps are ignored, flagged by ``active``)."""
        first = list(envs[: self.n])
        while len(first) < self.n:  # fewer envs than slots: pad and deactivate
            first.append(([], int(self.layout.cand[0])))
        self.set_envs(first)
        self.queue = list(envs)
        self.queue_next = min(self.n, len(envs))
        self.active = torch.arange(self.n) < len(envs)
        self.env_id = torch.arange(self.n)

    def set_state(self, pos, rem, t=None):
        """Put every environment in a given state (tests, export)."""
        self.pos = torch.as_tensor(pos, dtype=torch.long).clone()
        self.rem = torch.as_tensor(rem, dtype=torch.long).clone()
        self.t = torch.zeros(self.n, dtype=torch.long) if t is None else \
            torch.as_tensor(t, dtype=torch.long).clone()

    # ---- observation ----------------------------------------------------------------
    def obs_of(self, pos, rem) -> torch.Tensor:
        """Five maps [B, 5, 7, 7] (index [b][ch][r][c]) of positions and remaining masks."""
        n = pos.shape[0]
        flat = self.static.expand(n, N_CHANNELS, N_CELLS).clone()
        ar = torch.arange(n)
        flat[ar, 0, pos] = 1.0
        alive = ((rem[:, None] & self.bits[None, :]) != 0) & (self.tgt_cell >= 0)[: n]
        ch = 1 + self.tgt_type[:n]  # 1 A, 2 B
        cell = self.tgt_cell[:n].clamp(min=0)
        bi = ar[:, None].expand_as(cell)
        flat[bi[alive], ch[alive], cell[alive]] = 1.0
        return flat.view(n, N_CHANNELS, GRID, GRID)

    def obs(self) -> torch.Tensor:
        return self.obs_of(self.pos, self.rem)

    def steps_left(self) -> torch.Tensor:
        """Fraction of the episode's steps left, (max_steps - t) / max_steps (critic only)."""
        return (self.max_steps - self.t).float() / self.max_steps

    # ---- dynamics -------------------------------------------------------------------
    def transition(self, pos, rem, t, a):
        """Pure batched step: (pos', rem', t', reward float64, terminal, truncated,
        collected type (-1 none, 0 A, 1 B), collision)."""
        newpos = self.nxt[pos, a]
        coll = self.blk[pos, a]
        reward = torch.full(pos.shape, self.r_m, dtype=torch.float64)
        reward = reward + coll.double() * self.r_c
        # Collect: the lowest remaining target e on pos.
        on = (self.tgt_cell == pos[:, None]) & ((rem[:, None] & self.bits[None, :]) != 0)
        on = on & (a == 4)[:, None]
        hit = on.any(dim=1)
        e = torch.argmax(on.long(), dim=1)  # first True (argmax returns the first max)
        ty = self.tgt_type.gather(1, e[:, None]).squeeze(1)
        rem2 = torch.where(hit, rem & ~(1 << e), rem)
        reward = reward + hit.double() * torch.where(ty == 1, self.r_b, self.r_a).double()
        t2 = t + 1
        terminal = newpos == self.layout.terminal
        truncated = (~terminal) & (t2 >= self.max_steps)
        reward = reward + truncated.double() * self.r_f
        collected = torch.where(hit, ty, torch.full_like(ty, -1))
        return newpos, rem2, t2, reward, terminal, truncated, collected, coll

    def step(self, a: torch.Tensor):
        """Step every environment with actions a [B]. Returns a dict:
        reward (float32 [B]), terminal (reached F), truncated (time limit), done,
        obs_next (the maps after the step, before any reset), t_next (steps after the
        step), collected (-1/0 A/1 B), collision; then finished environments are reset."""
        a = a.long()
        pos2, rem2, t2, reward, terminal, truncated, collected, coll = self.transition(
            self.pos, self.rem, self.t, a)
        done = terminal | truncated
        obs_next = self.obs_of(pos2, rem2)
        out = dict(reward=reward.float(), reward64=reward, terminal=terminal,
                   truncated=truncated, done=done, obs_next=obs_next, t_next=t2.clone(),
                   collected=collected, collision=coll, active=self.active.clone())
        self.pos, self.rem, self.t = pos2, rem2, t2
        if bool(done.any()):
            if self.queue is not None:
                self._queue_reset(done)
            elif self.random_reset:
                self._draw(done)
            else:
                self._reset_idx(done.nonzero().flatten())
        return out

    def _queue_reset(self, done):
        for b in done.nonzero().flatten().tolist():
            if not self.active[b]:
                continue
            if self.queue_next < len(self.queue):
                targets, start = self.queue[self.queue_next]
                self.tgt_cell[b] = -1
                self.tgt_type[b] = 0
                for e, (ty, cell) in enumerate(targets):
                    self.tgt_type[b, e] = int(ty)
                    self.tgt_cell[b, e] = int(cell)
                self.n_t[b] = len(targets)
                self.start[b] = int(start)
                self.env_id[b] = self.queue_next
                self.queue_next += 1
            else:
                self.active[b] = False
            self._reset_idx(torch.tensor([b]))


def all_states_obs(layout: Layout, targets, n_targets: int | None = None):
    """Observations of every (remaining mask, cell) of one environment, in table order
    [2^n_t * 49, 5, 7, 7] (mask major, flat cell minor). targets: [(type, flat cell)]."""
    n_t = len(targets) if n_targets is None else n_targets
    env = BatchEnv(1, layout=layout, k_max=max(1, n_t))
    n = (1 << n_t) * N_CELLS
    big = BatchEnv.__new__(BatchEnv)
    big.__dict__.update(env.__dict__)
    big.n = n
    big.tgt_cell = torch.full((n, big.k_max), -1, dtype=torch.long)
    big.tgt_type = torch.zeros((n, big.k_max), dtype=torch.long)
    for e, (ty, cell) in enumerate(targets):
        big.tgt_cell[:, e] = int(cell)
        big.tgt_type[:, e] = int(ty)
    mask = torch.arange(1 << n_t).repeat_interleave(N_CELLS)
    cell = torch.arange(N_CELLS).repeat(1 << n_t)
    return big.obs_of(cell, mask)
