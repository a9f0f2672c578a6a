"""History inputs: which past signals the recurrent encoders read, and the wrapper that supplies them.

The paper names the variants ``o``, ``oa``, ``or``, ``oar``, ``oard``: the RNN input at step t is
``(o_t, a_{t-1}, r_{t-1}, d_{t-1})`` restricted to the chosen letters, with zeros at an episode's
first step.

Where each input comes from, in training and in acting alike:

- ``o``: the observation.
- ``a``: the previous action. The replay buffer has it; when acting, the policy keeps it in the
  recurrent state that ``predict`` returns, so nothing else is needed.
- ``r`` and ``d``: ``predict`` cannot know the previous reward or the done bit by itself, so
  :class:`HistoryWrapper` appends them to the observation (``[obs, r_{t-1}, d_{t-1}]``). An env
  may carry more columns than a model reads (e.g. ``r`` for an ``oa`` model, so that one env
  configuration serves a search over history inputs); the encoders use the ones they need. The
  policy's observation space is the wrapped one, so an unwrapped environment fails loudly with a
  shape error that names the fix, never with silent zeros. The replay buffer strips these
  columns on storage (the reward is already stored, the done bit takes one byte) and rebuilds
  them when sampling, so nothing is stored twice.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from stable_baselines3.common.preprocessing import is_image_space, is_image_space_channels_first
from stable_baselines3.common.type_aliases import GymEnv
from stable_baselines3.common.vec_env import VecEnv, VecTransposeImage

# the key is the envs' (zoo_envs stays free of torch and SB3, so the import goes this way)
from zoo_envs.wrappers import INNER_DONE_KEY

#: The history inputs used when none are given (the paper's choice for most "standard" POMDPs).
DEFAULT_HISTORY_INPUTS = "oa"


@dataclass(frozen=True)
class HistoryInputs:
    """Parsed history-input string such as ``"oar"``."""

    spec: str
    action: bool
    reward: bool
    done: bool

    @classmethod
    def parse(cls, spec: str) -> HistoryInputs:
        """Parse ``"o"`` followed by any of ``a``, ``r``, ``d`` in that order."""
        valid = isinstance(spec, str) and spec.startswith("o") and _is_ordered_subset(spec[1:], "ard")
        if not valid:
            raise ValueError(
                f"Unknown history_inputs {spec!r}: use 'o' followed by any of 'a' (previous action), "
                "'r' (previous reward), 'd' (done bit of multi-episode tasks) in that order, "
                "e.g. 'o', 'oa', 'or', 'oar', 'oard'."
            )
        return cls(spec=spec, action="a" in spec, reward="r" in spec, done="d" in spec)

    @property
    def env_columns(self) -> str:
        """The columns :class:`HistoryWrapper` appends to the observation, in order (``""``, ``"r"``, ``"d"``, ``"rd"``)."""
        return ("r" if self.reward else "") + ("d" if self.done else "")


def check_history_columns(columns: str) -> str:
    """Validate the layout of appended columns: ``""``, ``"r"``, ``"d"`` or ``"rd"``."""
    if not (isinstance(columns, str) and _is_ordered_subset(columns, "rd")):
        raise ValueError(f"history_columns={columns!r} must be '', 'r', 'd' or 'rd' (the columns HistoryWrapper appends)")
    return columns


def _is_ordered_subset(letters: str, alphabet: str) -> bool:
    positions = [alphabet.find(ch) for ch in letters]
    return all(p >= 0 for p in positions) and positions == sorted(set(positions))


def split_history_columns(obs: Any, n_columns: int) -> tuple[Any, Any]:
    """Split a (possibly wrapped) observation into ``(observation, appended history columns)``.

    Works on numpy arrays and torch tensors of any leading shape. This is the one place that
    knows the layout ``[obs, r_{t-1}, d_{t-1}]`` written by :class:`HistoryWrapper`.
    """
    if n_columns == 0:
        return obs, obs[..., :0]
    return obs[..., :-n_columns], obs[..., -n_columns:]


def observation_shape(observation_space: spaces.Box, history_columns: str) -> tuple[int, ...]:
    """Shape of one observation without its appended history columns: ``(obs_dim,)``, or an image's shape."""
    if len(observation_space.shape) == 1:
        return (observation_space.shape[0] - len(history_columns),)
    if history_columns:
        raise ValueError(
            f"HistoryWrapper columns {history_columns!r} (previous reward / done bit) cannot be appended to the "
            f"image observations {observation_space}: use history_inputs 'o' or 'oa' with images."
        )
    return tuple(observation_space.shape)


def history_columns_of(env: gym.Env) -> str | None:
    """The columns a :class:`HistoryWrapper` inside ``env`` appends, or ``None`` if there is none."""
    while isinstance(env, gym.Wrapper):
        if isinstance(env, HistoryWrapper):
            return env.history_columns
        env = env.env
    return None


class HistoryWrapper(gym.Wrapper):
    """Append the previous reward and/or the done bit to each observation.

    The observation becomes ``[obs, r_{t-1}, d_{t-1}]`` (only the columns the history inputs ask
    for), with zeros after ``reset``. ``d_{t-1}`` is ``info["inner_done"]`` of the previous step,
    which the multi-episode (meta-RL) environments of ``zoo_envs`` report.

    Put it outside every wrapper that changes rewards, so that the appended reward is the reward
    the algorithm stores (the replay buffer checks this).

    :param env: environment with a flat ``Box`` observation space
    :param history_inputs: history-input string of the model, e.g. ``"oar"``
    """

    def __init__(self, env: gym.Env, history_inputs: str = "oar") -> None:
        super().__init__(env)
        self.history_inputs = HistoryInputs.parse(history_inputs).spec
        self.history_columns = HistoryInputs.parse(history_inputs).env_columns
        space = env.observation_space
        if not (isinstance(space, spaces.Box) and len(space.shape) == 1):
            raise ValueError(
                f"HistoryWrapper needs a flat Box observation space, got {space}: "
                "flatten it first (gymnasium.wrappers.FlattenObservation) or use history inputs "
                "without 'r'/'d'."
            )
        extra_low = np.array([-np.inf if c == "r" else 0.0 for c in self.history_columns], dtype=space.dtype)
        extra_high = np.array([np.inf if c == "r" else 1.0 for c in self.history_columns], dtype=space.dtype)
        self.observation_space = spaces.Box(
            low=np.concatenate([space.low, extra_low]),
            high=np.concatenate([space.high, extra_high]),
            dtype=space.dtype,
        )

    def _augment(self, obs: np.ndarray, reward: SupportsFloat, done_bit: bool) -> np.ndarray:
        augmented = np.empty(self.observation_space.shape, dtype=self.observation_space.dtype)  # once per step
        start = len(augmented) - len(self.history_columns)
        augmented[:start] = obs
        for i, column in enumerate(self.history_columns, start=start):
            augmented[i] = float(reward) if column == "r" else float(done_bit)
        return augmented

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        return self._augment(obs, 0.0, False), info

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        done_bit = False
        if "d" in self.history_columns:
            if INNER_DONE_KEY not in info:
                raise KeyError(
                    f"history input 'd' reads info[{INNER_DONE_KEY!r}] (True on the step that ends an "
                    "inner episode of a multi-episode task), but this environment does not report it. "
                    "Use the multi-episode envs of zoo_envs, add the key to your env, or drop 'd' from "
                    "history_inputs."
                )
            done_bit = bool(info[INNER_DONE_KEY])
        return self._augment(obs, reward, done_bit), reward, terminated, truncated, info


# ---------------------------------------------------------------------------------------------- envs of a model
def history_of(policy_kwargs: dict[str, Any] | None) -> HistoryInputs:
    """The history inputs of a model's ``policy_kwargs`` (the default ones if not given)."""
    return HistoryInputs.parse((policy_kwargs or {}).get("history_inputs", DEFAULT_HISTORY_INPUTS))


def _vec_env_fix(history: HistoryInputs) -> str:
    return (
        f"build it from environments wrapped with HistoryWrapper(env, history_inputs={history.spec!r}), e.g. "
        f"make_vec_env(env_id, n_envs, wrapper_class=HistoryWrapper, wrapper_kwargs=dict(history_inputs={history.spec!r})), "
        "or pass a single gymnasium env (the algorithm wraps it)"
    )


def env_history_columns(env: GymEnv) -> str:
    """The columns a HistoryWrapper inside ``env`` (a gymnasium env or a VecEnv) appends; ``""`` without one."""
    if not isinstance(env, VecEnv):
        return history_columns_of(env) or ""
    wrapped = env.env_is_wrapped(HistoryWrapper)
    if any(wrapped) != all(wrapped):
        raise ValueError("Only some environments of the VecEnv are wrapped with HistoryWrapper: wrap all of them.")
    return env.get_attr("history_columns", [0])[0] if all(wrapped) else ""


def wrap_for_history(env: GymEnv | str, history: HistoryInputs, layout: str | None = None) -> tuple[GymEnv, str]:
    """Make ``env`` give the observations the history inputs read; return it with its appended columns.

    A gymnasium env (or an env id) without a :class:`HistoryWrapper` gets one when the inputs need
    the previous reward or done bit (with the columns ``layout`` if given: a loaded model's). A VecEnv
    cannot be wrapped from outside, so it must already contain one. An env may carry more columns
    than the inputs read; with ``layout`` given it must carry exactly those.
    """
    if isinstance(env, str):
        env = gym.make(env)
    found = env_history_columns(env)
    if not isinstance(env, VecEnv) and history_columns_of(env) is None and (layout or history.env_columns):
        env = HistoryWrapper(env, "o" + (history.env_columns if layout is None else layout))
        found = env_history_columns(env)
    missing = set(history.env_columns) - set(found)
    if missing or (layout is not None and found != layout):
        need = history.env_columns if layout is None else layout
        raise ValueError(
            f"history_inputs={history.spec!r} needs the observation columns {need!r} appended by HistoryWrapper, but the "
            f"env's observations carry {found!r}: "
            + (_vec_env_fix(history) if isinstance(env, VecEnv) else f"wrap it with HistoryWrapper(env, {('o' + need)!r}).")
        )
    return env, found


def model_space(space: spaces.Space) -> spaces.Space:
    """The space a model sees for an env's ``space``: channels-last images are transposed, as SB3 does."""
    if is_image_space(space) and not is_image_space_channels_first(space):  # type: ignore[arg-type]
        return VecTransposeImage.transpose_space(space)  # type: ignore[arg-type]
    return space
