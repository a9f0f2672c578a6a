"""Small numerical helpers of the training steps."""

from __future__ import annotations

from collections.abc import Callable, Iterable

import numpy as np
import torch as th
from torch import nn


def one_hot(indices: np.ndarray, n: int) -> np.ndarray:
    """float32 one-hot vectors of ``n`` entries for integer ``indices`` of any shape (shape ``(*indices.shape, n)``)."""
    return np.eye(n, dtype=np.float32)[np.asarray(indices, dtype=np.int64)]


class NonFiniteLossError(ValueError):
    """A training loss is NaN or infinite (the update that computed it is not applied).

    A ``ValueError``, so that tools treating bad hyperparameters as such (rl-zoo3 prunes an optuna
    trial on it) handle a diverging trial.
    """


def masked_mean(values: th.Tensor, mask: th.Tensor) -> th.Tensor:
    """``sum(mask * values) / max(sum(mask), 1)``: the mean over the real (unpadded) steps."""
    return (values * mask).sum() / mask.sum().clamp(min=1.0)


def critic_loss(q_values: list[th.Tensor], target_q: th.Tensor, mask: th.Tensor) -> th.Tensor:
    """``sum_i masked_mean((Q_i(h_t, a_t) - y_t)^2)``: the squared TD errors of every Q head over the real steps."""
    return sum(masked_mean((q - target_q) ** 2, mask) for q in q_values)  # type: ignore[return-value]


def check_td_lambda(td_lambda: float) -> float:
    """Validate the lambda of the critic targets: a number in [0, 1]."""
    if not 0.0 <= td_lambda <= 1.0:
        raise ValueError(f"td_lambda={td_lambda} is invalid: use a value in [0, 1] (0: one-step targets)")
    return float(td_lambda)


def lambda_returns(kept: th.Tensor, bootstrap: th.Tensor, mask: th.Tensor, gamma: float, td_lambda: float) -> th.Tensor:
    """Soft Peng's Q(lambda) targets of a batch of windows, without a loop over time.

    The one-step target of transition ``t`` is split as ``y_t = kept_t + bootstrap_t``:
    ``bootstrap_t = gamma (1 - terminated_t) Q'(h_{t+1}, .)`` is the part that a longer return
    replaces with what followed, ``kept_t`` the reward plus the entropy bonus of ``h_{t+1}`` (SAC) that
    stays. The target is the recursion
    ``G_t = kept_t + (1 - lambda) bootstrap_t + lambda gamma G_{t+1}``, with ``G_t = kept_t + bootstrap_t``
    at the window's last real step (where the window was cut, or the episode ended), computed as the
    discounted sum ``G_t = sum_{j >= t} (lambda gamma)^(j - t) x_j`` of
    ``x_j = kept_j + (1 - lambda) bootstrap_j`` (``kept_j + bootstrap_j`` at the last step).
    ``lambda = 0`` is the one-step target, ``lambda = 1`` the return to the window's end. The
    real steps of a window are one run of each row (the buffer pads at the end, a burn-in comes
    before them); the weights are not corrected for off-policy actions (Peng's Q(lambda), as in
    R2D2's n-step returns).

    :param kept: ``(B, T)``
    :param bootstrap: ``(B, T)``
    :param mask: ``(B, T)``, 1.0 on the steps the losses read (one run of each row)
    """
    if td_lambda == 0.0:
        return kept + bootstrap
    last = mask - th.nn.functional.pad(mask[:, 1:], (0, 1))  # 1.0 at each window's last real step
    x = mask * (kept + bootstrap * (1.0 - td_lambda * (1.0 - last)))
    steps = th.arange(mask.shape[1], device=mask.device)
    ahead = steps[None, :] - steps[:, None]  # (t, j) -> j - t
    weights = th.where(ahead >= 0, (td_lambda * gamma) ** ahead.clamp(min=0).to(x.dtype), 0.0)
    return x @ weights.T


def polyak_update(params: list[th.Tensor], target_params: list[th.Tensor], tau: float) -> None:
    """``target <- (1 - tau) * target + tau * online``, in one fused call over all tensors."""
    with th.no_grad():
        th._foreach_lerp_(target_params, params, tau)


def grad_norm(module: nn.Module) -> float:
    """L2 norm of the gradients of a module's parameters (0 where none were computed)."""
    grads = [p.grad for p in module.parameters() if p.grad is not None]
    if not grads:
        return 0.0
    return th.linalg.vector_norm(th.stack(th._foreach_norm(grads))).item()


def optimizer_step(
    optimizer: th.optim.Optimizer,
    loss: th.Tensor,
    params: Iterable[th.Tensor],
    max_grad_norm: float | None,
    monitor: nn.Module,
    check: Callable[[float], float] = float,
) -> tuple[float, float]:
    """``zero_grad``, backward, optional gradient-norm clipping, step.

    :param check: called with the loss value after the backward pass and before the step; it may raise
        (a non-finite loss) so that the parameters are left as they were
    :return: the loss value and ``monitor``'s gradient norm before clipping
    """
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    norm = grad_norm(monitor)
    value = check(loss.item())  # the gradient norm above has already waited for the backward pass
    if max_grad_norm is not None:
        th.nn.utils.clip_grad_norm_(list(params), max_grad_norm)
    optimizer.step()
    return value, norm


class frozen:
    """Context manager that stops gradients into some parameters; each one's ``requires_grad`` is restored on exit."""

    def __init__(self, params: list[nn.Parameter]) -> None:
        self.params = params
        self._saved: list[bool] = []

    def __enter__(self) -> None:
        self._saved = [p.requires_grad for p in self.params]
        for p in self.params:
            p.requires_grad_(False)

    def __exit__(self, *exc: object) -> None:
        for p, requires_grad in zip(self.params, self._saved):
            p.requires_grad_(requires_grad)
