"""Critic targets: lambda-returns by hand and against a step-by-step recursion, ends of windows, wiring."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from toy_envs import CueEnv, cue_env, tiny

from sb3_recurrent_offpolicy import RecurrentSAC, RecurrentSACD, RecurrentTD3
from sb3_recurrent_offpolicy.common import off_policy_algorithm
from sb3_recurrent_offpolicy.common.utils import lambda_returns

ALGOS = [RecurrentTD3, RecurrentSAC, RecurrentSACD]


def recursion(kept: th.Tensor, bootstrap: th.Tensor, mask: th.Tensor, gamma: float, lam: float) -> th.Tensor:
    """The definition, one step at a time from each window's last real step backwards."""
    out = th.zeros_like(kept)
    for b in range(kept.shape[0]):
        last = int(mask[b].sum()) - 1
        for t in range(last, -1, -1):
            if t == last:
                out[b, t] = kept[b, t] + bootstrap[b, t]
            else:
                out[b, t] = kept[b, t] + (1 - lam) * bootstrap[b, t] + lam * gamma * out[b, t + 1]
    return out


def test_lambda_returns_by_hand():
    # one window of 3 real steps and 1 padded step, gamma 0.5, lambda 0.5 (so lambda * gamma = 0.25)
    kept = th.tensor([[1.0, 2.0, 3.0, 99.0]])
    bootstrap = th.tensor([[4.0, 8.0, 12.0, 99.0]])
    mask = th.tensor([[1.0, 1.0, 1.0, 0.0]])
    g2 = 3 + 12  # last real step: the one-step target
    g1 = 2 + 0.5 * 8 + 0.25 * g2  # 9.75
    g0 = 1 + 0.5 * 4 + 0.25 * g1  # 5.4375
    out = lambda_returns(kept, bootstrap, mask, gamma=0.5, td_lambda=0.5)
    np.testing.assert_allclose(out[0, :3].numpy(), [g0, g1, g2], rtol=1e-6)
    assert out[0, 3] == 0.0  # padding carries nothing back


def test_lambda_zero_is_one_step_and_one_is_the_return_to_the_window_end():
    gen = th.Generator().manual_seed(0)
    kept, bootstrap = th.randn(3, 6, generator=gen), th.randn(3, 6, generator=gen)
    mask = (th.arange(6)[None] < th.tensor([6, 4, 1])[:, None]).float()
    np.testing.assert_array_equal(lambda_returns(kept, bootstrap, mask, 0.9, 0.0).numpy(), (kept + bootstrap).numpy())
    full = lambda_returns(kept, bootstrap, mask, 0.9, 1.0)
    # window 1 (4 real steps): sum_{j=t}^{3} 0.9^(j-t) kept_j + 0.9^(3-t) bootstrap_3
    expected = [sum(0.9 ** (j - t) * kept[1, j] for j in range(t, 4)) + 0.9 ** (3 - t) * bootstrap[1, 3] for t in range(4)]
    np.testing.assert_allclose(full[1, :4].numpy(), th.stack(expected).numpy(), rtol=1e-5)
    np.testing.assert_allclose(full[2, 0].item(), (kept[2, 0] + bootstrap[2, 0]).item(), rtol=1e-6)


@pytest.mark.parametrize("lam", [0.3, 0.9, 1.0])
def test_lambda_returns_match_the_recursion(lam):
    gen = th.Generator().manual_seed(1)
    kept, bootstrap = th.randn(5, 9, generator=gen), th.randn(5, 9, generator=gen)
    mask = (th.arange(9)[None] < th.tensor([9, 7, 3, 1, 5])[:, None]).float()
    out = lambda_returns(kept, bootstrap, mask, 0.97, lam)
    np.testing.assert_allclose((out * mask).numpy(), recursion(kept, bootstrap, mask, 0.97, lam).numpy(), atol=1e-5)


@pytest.mark.parametrize("lam", [0.0, 0.6, 1.0])
def test_lambda_returns_after_a_burn_in_are_those_of_the_window_alone(lam):
    """A burn-in's steps (mask 0 before the window) change nothing in the window's targets."""
    gen = th.Generator().manual_seed(2)
    kept, bootstrap = th.randn(3, 10, generator=gen), th.randn(3, 10, generator=gen)
    warm, steps = [0, 2, 4], [6, 6, 3]  # the last window's episode ends 3 steps in
    band = th.zeros(3, 10)
    for b in range(3):
        band[b, warm[b] : warm[b] + steps[b]] = 1.0
    out = lambda_returns(kept, bootstrap, band, 0.95, lam)
    for b in range(3):
        alone = slice(warm[b], 10)
        expected = lambda_returns(kept[b : b + 1, alone], bootstrap[b : b + 1, alone], band[b : b + 1, alone], 0.95, lam)
        n = steps[b]
        np.testing.assert_allclose(out[b, warm[b] : warm[b] + n].numpy(), expected[0, :n].numpy(), rtol=1e-5, atol=1e-6)


def test_targets_bootstrap_at_truncation_and_not_at_termination():
    # terminated episodes of 4 steps: the last step's target is its reward alone, the earlier ones carry it back
    model = RecurrentTD3("MlpLstmPolicy", CueEnv(horizon=6, terminate_at=4), td_lambda=0.5, **tiny(learning_starts=100))
    model.learn(8)
    batch = model.replay_buffer.sample(2, context_length=-1)
    next_q = th.full_like(batch.rewards, 10.0)
    target = model._critic_targets(batch, next_q)
    np.testing.assert_array_equal(batch.terminated.numpy(), [[0, 0, 0, 1]] * 2)
    g = model.gamma
    expected = recursion(batch.rewards, g * (1 - batch.terminated) * next_q, batch.mask, g, 0.5)
    np.testing.assert_allclose(target.numpy(), expected.numpy(), rtol=1e-6)
    np.testing.assert_allclose(target[:, 3].numpy(), batch.rewards[:, 3].numpy())
    # a window cut from a truncated episode (time limit 6, windows of 5): its last step bootstraps in full
    model = RecurrentTD3("MlpLstmPolicy", CueEnv(horizon=6), td_lambda=0.5, **tiny(learning_starts=100))
    model.learn(12)
    batch = model.replay_buffer.sample(8)
    assert not batch.terminated.any()
    target = model._critic_targets(batch, th.full_like(batch.rewards, 10.0))
    last = batch.mask.sum(dim=1).long() - 1
    rows = th.arange(8)
    np.testing.assert_allclose(target[rows, last].numpy(), (batch.rewards[rows, last] + g * 10.0).numpy(), rtol=1e-6)


@pytest.mark.parametrize("algo", ALGOS)
def test_every_algorithm_trains_on_its_lambda_returns(algo, monkeypatch):
    calls = []

    def recording(kept, bootstrap, mask, gamma, td_lambda):
        calls.append((kept, bootstrap, mask, gamma, td_lambda))
        return lambda_returns(kept, bootstrap, mask, gamma, td_lambda)

    monkeypatch.setattr(off_policy_algorithm, "lambda_returns", recording)
    kwargs = dict(ent_coef=0.2) if algo is not RecurrentTD3 else {}
    model = algo("MlpLstmPolicy", cue_env(algo), td_lambda=0.8, **tiny(), **kwargs)
    model.learn(40)
    assert len(calls) == model._n_updates > 0
    assert all(call[3] == model.gamma and call[4] == 0.8 for call in calls)
    kept, _, mask = calls[-1][:3]
    rewards = model.replay_buffer.rewards  # CueEnv pays 0 or 1: the entropy bonus of SAC shows as other values
    assert set(np.unique(rewards[: model.replay_buffer.size()])) <= {0.0, 1.0}
    bonus = kept[mask.bool()]
    if algo is RecurrentTD3:
        assert set(bonus.unique().tolist()) <= {0.0, 1.0}
    elif algo is RecurrentSACD:  # gamma * alpha * H(pi(.|h_{t+1})), 0 < H <= log 2 (CueEnv has 2 actions)
        off = bonus - bonus.round()
        assert (off > 0).all() and (off <= 0.99 * 0.2 * np.log(2) + 1e-6).all()
    else:
        assert not th.isin(bonus, th.tensor([0.0, 1.0])).all()


def test_td_lambda_is_checked_and_saved(tmp_path):
    for bad in (-0.1, 1.5):
        with pytest.raises(ValueError, match="td_lambda"):
            RecurrentSAC("MlpLstmPolicy", CueEnv(), td_lambda=bad)
    model = RecurrentSACD("MlpLstmPolicy", CueEnv(discrete=True), td_lambda=0.7, **tiny())
    model.save(tmp_path / "model.zip")
    assert RecurrentSACD.load(tmp_path / "model.zip").td_lambda == 0.7
    assert RecurrentTD3("MlpLstmPolicy", CueEnv(), **tiny()).td_lambda == 0.0  # the paper's one-step target by default
