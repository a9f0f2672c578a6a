"""Small numerical helpers of the training steps."""

from __future__ import annotations

from collections.abc import Iterable

import torch as th
from torch import nn


def masked_mean(values: th.Tensor, mask: th.Tensor) -> th.Tensor:
    """``sum(mask * values) / max(sum(mask), 1)``: the mean over the real (unpadded) steps."""
    return (values * mask).sum() / mask.sum().clamp(min=1.0)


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
) -> float:
    """``zero_grad``, backward, optional gradient-norm clipping, step; returns ``monitor``'s gradient norm before clipping."""
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    norm = grad_norm(monitor)
    if max_grad_norm is not None:
        th.nn.utils.clip_grad_norm_(list(params), max_grad_norm)
    optimizer.step()
    return norm


class frozen:
    """Context manager that stops gradients into some parameters (their ``requires_grad`` is restored on exit)."""

    def __init__(self, params: list[nn.Parameter]) -> None:
        self.params = params

    def __enter__(self) -> None:
        for p in self.params:
            p.requires_grad_(False)

    def __exit__(self, *exc: object) -> None:
        for p in self.params:
            p.requires_grad_(True)
