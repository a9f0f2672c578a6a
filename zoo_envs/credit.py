"""The paper's temporal-credit-assignment tasks, pure numpy: Delayed-Catch and Key-to-Door.

Both pay (most of) their reward long after the actions that earned it, so an agent has to carry
the credit back through its memory. Neither has a hidden task or an oracle variant; both end
their own episode (``terminated=True``) after a fixed number of steps at the latest, so they are
registered without a ``TimeLimit`` and their size kwargs may lengthen an episode freely.

Delayed-Catch (:class:`DelayedCatchEnv`): a 7x7 grid, observed as a uint8 image (7, 7, 1) in
{0, 255}: the fruit and the paddle are 255, the rest 0. Actions: 0 left, 1 stay, 2 right (the
paddle, on the bottom row, starts in the middle column and stays inside the grid). A run is 7
steps: a fruit appears on row 0 at a uniform random column; on each of steps 1-6 the paddle
moves and the fruit falls one row, and on step 6 it reaches the bottom row, where it is caught if
it shares the paddle's column; on step 7 the paddle moves, the fruit vanishes and the next run's
fruit appears on row 0. An episode is ``runs`` runs (7 x runs steps); the reward is 0 on every
step but the last, which pays the number of catches (optimum ``runs``). ``info["catches"]``:
catches so far.

Key-to-Door (:class:`KeyToDoorEnv`): three rooms in turn, observed through a 5x5 RGB view
centred on the agent (uint8, (5, 5, 3); cells outside the room are drawn as wall). Actions: 0 up,
1 down, 2 left, 3 right; a move into a wall (or a locked door) leaves the agent where it is.

- Phase 1, ``key_steps`` (15) steps: the key room, interior 3x3 inside walls (5x5). The agent
  and the key start on two distinct random interior cells; stepping on the key picks it up.
  No reward.
- Phase 2, ``distractor_steps`` (60) steps: the apple room, interior 5x5 inside walls (7x7).
  The agent starts in the centre, ``n_apples`` (10) apples on distinct random interior cells
  other than the centre; stepping on an apple eats it and pays +1 at once. An eaten apple is
  gone, unless ``respawn_apples=True``: then a new one appears at once on a random interior cell
  that holds neither the agent nor an apple.
- Phase 3, ``door_steps`` (10) steps: the door room, interior 3x3 inside walls (5x5), the door
  in the middle of the top wall (room cell (0, 2)); the agent starts on a random interior cell.
  With the key, stepping onto the door opens it: +5 and the episode ends (terminated). Without
  the key the door is locked and acts as wall.

When a phase's steps run out the agent is moved to the next room; the step that spends a
phase's last step already returns the next room's view (the only sign of the change; holding the
key is never drawn). The episode ends (terminated) when the door opens or phase 3's steps run out.
The layout of all three rooms is drawn at reset. Colours: wall (128, 128, 128), floor (0, 0, 0),
agent (255, 255, 255), key (255, 255, 0), apple (0, 255, 0), door (0, 0, 255). Every step reports
``info["phase"]`` (the phase the step was taken in), ``info["has_key"]``, ``info["door_opened"]``,
``info["is_success"]`` (= door opened; what SB3's ``EvalCallback`` reads at the last step) and
``info["apples"]`` (apples eaten so far).

Both accept ``render_mode="rgb_array"``: the grid (Delayed-Catch) or the whole current room
(Key-to-Door), ``SCALE`` pixels per cell.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

#: rendered pixels per grid cell
SCALE = 16
#: (row, column)
Cell = tuple[int, int]


def _upscale(image: np.ndarray) -> np.ndarray:
    """An (h, w, c) image as (h * SCALE, w * SCALE, 3) uint8 (one channel is repeated)."""
    big = np.repeat(np.repeat(image, SCALE, axis=0), SCALE, axis=1)
    return np.repeat(big, 3, axis=2) if big.shape[2] == 1 else big


def _check_render_mode(render_mode: str | None) -> str | None:
    if render_mode not in (None, "rgb_array"):
        raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
    return render_mode


def _discrete_action(action: Any, n: int) -> int:
    """An action (int, numpy scalar or size-1 array) as a Python int in [0, n)."""
    value = int(np.asarray(action).item())
    if not 0 <= value < n:
        raise ValueError(f"action must be in [0, {n}), got {action!r}")
    return value


# -- Delayed-Catch ----------------------------------------------------------------------------------
class DelayedCatchEnv(gym.Env):
    """Catch with the reward delayed to the episode's last step: memory of the catches made.

    State (public for scripted policies and tests): ``paddle_col``, ``fruit`` ((row, column) or
    None between runs), ``catches``, ``t`` (steps taken), ``fruit_columns`` (one per run, drawn at
    reset).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}
    #: grid rows and columns
    SIZE = 7
    #: steps per run: 6 to fall to the bottom row, 1 for the next fruit to appear
    RUN_STEPS = 7

    def __init__(self, runs: int = 40, render_mode: str | None = None) -> None:
        if runs < 1:
            raise ValueError(f"runs must be at least 1, got {runs}")
        self.runs = int(runs)
        #: the episode's length: it terminates on this step
        self.episode_steps = self.RUN_STEPS * self.runs
        self.render_mode = _check_render_mode(render_mode)
        self.observation_space = spaces.Box(0, 255, shape=(self.SIZE, self.SIZE, 1), dtype=np.uint8)
        self.action_space = spaces.Discrete(3)
        self.paddle_col = self.SIZE // 2
        self.fruit: Cell | None = None
        self.catches = 0
        self.t = 0
        self.fruit_columns = np.zeros(self.runs, dtype=np.int64)

    def _obs(self) -> np.ndarray:
        obs = np.zeros((self.SIZE, self.SIZE, 1), dtype=np.uint8)
        obs[self.SIZE - 1, self.paddle_col, 0] = 255
        if self.fruit is not None:
            obs[self.fruit[0], self.fruit[1], 0] = 255
        return obs

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """New episode: the paddle in the middle, every run's fruit column drawn, run 1's fruit on row 0."""
        super().reset(seed=seed)
        self.fruit_columns = self.np_random.integers(0, self.SIZE, size=self.runs)
        self.paddle_col = self.SIZE // 2
        self.fruit = (0, int(self.fruit_columns[0]))
        self.catches = 0
        self.t = 0
        return self._obs(), {"catches": 0}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Move the paddle, then drop the fruit (or replace a landed one); pay the catches at the end."""
        if self.t >= self.episode_steps:
            raise RuntimeError("the episode has ended: call reset()")
        move = _discrete_action(action, 3) - 1
        self.paddle_col = min(max(self.paddle_col + move, 0), self.SIZE - 1)
        self.t += 1
        phase = self.t % self.RUN_STEPS  # 1..6: falling, 0: the run's 7th step
        if phase == 0:
            run = self.t // self.RUN_STEPS  # index of the next run
            self.fruit = (0, int(self.fruit_columns[run])) if run < self.runs else None
        else:
            assert self.fruit is not None
            self.fruit = (phase, self.fruit[1])
            if phase == self.SIZE - 1 and self.fruit[1] == self.paddle_col:
                self.catches += 1
        terminated = self.t == self.episode_steps
        reward = float(self.catches) if terminated else 0.0
        return self._obs(), reward, terminated, False, {"catches": self.catches}

    def render(self) -> np.ndarray | None:
        """The grid, upscaled to RGB (``render_mode="rgb_array"``), else None."""
        return _upscale(self._obs()) if self.render_mode == "rgb_array" else None


# -- Key-to-Door ------------------------------------------------------------------------------------
WALL, FLOOR, AGENT, KEY, APPLE, DOOR = range(6)
#: cell code -> RGB colour
PALETTE = np.array([(128, 128, 128), (0, 0, 0), (255, 255, 255), (255, 255, 0), (0, 255, 0), (0, 0, 255)], dtype=np.uint8)
#: action -> (row, column) displacement: up, down, left, right
MOVES: tuple[Cell, ...] = ((-1, 0), (1, 0), (0, -1), (0, 1))
#: view radius: the view is (2 * VIEW + 1) cells square
VIEW = 2


def _room(interior: int) -> np.ndarray:
    """Cell codes of an empty square room: ``interior`` x ``interior`` floor inside one wall."""
    room = np.full((interior + 2, interior + 2), WALL, dtype=np.int64)
    room[1:-1, 1:-1] = FLOOR
    return room


class KeyToDoorEnv(gym.Env):
    """Key-to-Door: a key picked up early opens a door paid for late, with apples in between.

    State (public for scripted policies and tests): ``phase`` (1, 2, 3), ``agent`` (room cell),
    ``key`` (room-1 cell, None once picked), ``door`` (room-3 cell), ``apples`` (set of room-2
    cells), ``has_key``, ``door_opened``, ``grid`` (cell codes of the current room, walls included).
    :meth:`action_toward` steps toward a cell (columns first, then rows).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}
    #: interior side of the key, apple and door rooms
    INTERIORS = (3, 5, 3)
    #: the door's cell in the door room: the middle of the top wall
    DOOR_CELL: Cell = (0, 2)
    DOOR_REWARD = 5.0
    APPLE_REWARD = 1.0

    def __init__(
        self,
        key_steps: int = 15,
        distractor_steps: int = 60,
        door_steps: int = 10,
        n_apples: int = 10,
        respawn_apples: bool = False,
        render_mode: str | None = None,
    ) -> None:
        if key_steps < 1 or door_steps < 1 or distractor_steps < 0:
            raise ValueError("key_steps and door_steps must be at least 1, distractor_steps at least 0")
        if not 0 <= n_apples < self.INTERIORS[1] ** 2:
            raise ValueError(f"n_apples must be in [0, {self.INTERIORS[1] ** 2 - 1}], got {n_apples}")
        self.phase_steps = (int(key_steps), int(distractor_steps), int(door_steps))
        #: the longest episode (the door not opened)
        self.episode_steps = sum(self.phase_steps)
        self.n_apples = int(n_apples)
        self.respawn_apples = bool(respawn_apples)
        self.render_mode = _check_render_mode(render_mode)
        side = 2 * VIEW + 1
        self.observation_space = spaces.Box(0, 255, shape=(side, side, 3), dtype=np.uint8)
        self.action_space = spaces.Discrete(4)
        self.phase = 1
        self.agent: Cell = (1, 1)
        self.key: Cell | None = None
        self.door: Cell = self.DOOR_CELL
        self.apples: set[Cell] = set()
        self.has_key = False
        self.door_opened = False
        self.grid = _room(self.INTERIORS[0])
        self._starts: list[Cell] = []
        self._phase_t = 0
        self._apples_eaten = 0
        self._done = True

    # -- layout ------------------------------------------------------------------------------------
    def _interior_cells(self, phase: int) -> list[Cell]:
        n = self.INTERIORS[phase - 1]
        return [(r, c) for r in range(1, n + 1) for c in range(1, n + 1)]

    def _draw_cells(self, cells: list[Cell], k: int) -> list[Cell]:
        """``k`` distinct cells of ``cells``, drawn with the env's generator."""
        picks = self.np_random.choice(len(cells), size=k, replace=False)
        return [cells[i] for i in picks.tolist()]

    def _enter(self, phase: int) -> None:
        """Move the agent into ``phase``'s room (its layout was drawn at reset)."""
        self.phase, self._phase_t = phase, 0
        self.agent = self._starts[phase - 1]
        self.grid = _room(self.INTERIORS[phase - 1])
        if phase == 1 and self.key is not None:
            self.grid[self.key] = KEY
        elif phase == 2:
            for cell in self.apples:
                self.grid[cell] = APPLE
        elif phase == 3:
            self.grid[self.door] = DOOR

    def _obs(self) -> np.ndarray:
        padded = np.pad(self.grid, VIEW, constant_values=WALL)
        r, c = self.agent
        codes = padded[r : r + 2 * VIEW + 1, c : c + 2 * VIEW + 1].copy()
        codes[VIEW, VIEW] = AGENT
        return PALETTE[codes]

    def _info(self, phase: int) -> dict[str, Any]:
        return {
            "phase": phase,
            "has_key": self.has_key,
            "door_opened": self.door_opened,
            "is_success": self.door_opened,
            "apples": self._apples_eaten,
        }

    # -- helpers for scripted policies -------------------------------------------------------------------
    def action_toward(self, target: Cell) -> int:
        """The action one step closer to ``target`` in the current room: columns first, then rows.

        Columns first reaches the door in the top wall from any interior cell. At ``target`` it
        returns "up" (a move that changes nothing there unless up is free).
        """
        (r, c), (tr, tc) = self.agent, target
        if c != tc:
            return 3 if tc > c else 2
        return 1 if tr > r else 0

    # -- gymnasium API ---------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """New episode: the three rooms' layouts drawn, the agent in the key room."""
        super().reset(seed=seed)
        start1, self.key = self._draw_cells(self._interior_cells(1), 2)
        centre = (self.INTERIORS[1] // 2 + 1,) * 2
        free2 = [cell for cell in self._interior_cells(2) if cell != centre]
        self.apples = set(self._draw_cells(free2, self.n_apples))
        (start3,) = self._draw_cells(self._interior_cells(3), 1)
        self._starts = [start1, centre, start3]
        self.has_key = self.door_opened = self._done = False
        self._apples_eaten = 0
        self._enter(1)
        return self._obs(), self._info(1)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Move (walls and a locked door block), collect what is there, then change room if the phase is over."""
        if self._done:
            raise RuntimeError("the episode has ended: call reset()")
        dr, dc = MOVES[_discrete_action(action, 4)]
        target = (self.agent[0] + dr, self.agent[1] + dc)
        code = self.grid[target]
        reward = 0.0
        if code == DOOR and self.has_key:
            self.agent, self.door_opened, reward = target, True, self.DOOR_REWARD
        elif code not in (WALL, DOOR):
            self.agent = target
            if code == KEY:
                self.has_key, self.key = True, None
                self.grid[target] = FLOOR
            elif code == APPLE:
                reward = self.APPLE_REWARD
                self._apples_eaten += 1
                self.apples.discard(target)
                self.grid[target] = FLOOR
                if self.respawn_apples:
                    free = [cell for cell in self._interior_cells(2) if cell != target and cell not in self.apples]
                    (cell,) = self._draw_cells(free, 1)
                    self.apples.add(cell)
                    self.grid[cell] = APPLE
        phase = self.phase
        self._phase_t += 1
        while not self.door_opened and self.phase < 3 and self._phase_t >= self.phase_steps[self.phase - 1]:
            self._enter(self.phase + 1)
        terminated = self.door_opened or (self.phase == 3 and self._phase_t >= self.phase_steps[2])
        self._done = terminated
        return self._obs(), reward, terminated, False, self._info(phase)

    def render(self) -> np.ndarray | None:
        """The whole current room with the agent, upscaled (``render_mode="rgb_array"``), else None."""
        if self.render_mode != "rgb_array":
            return None
        codes = self.grid.copy()
        codes[self.agent] = AGENT
        return _upscale(PALETTE[codes])
