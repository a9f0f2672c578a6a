"""The training step's pieces: the squashed-Gaussian log-probability, the SAC losses, frozen(), non-finite losses."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from torch.distributions import Normal, TanhTransform, TransformedDistribution
from toy_envs import cue_env, tiny

from sb3_recurrent_offpolicy import RecurrentSAC, RecurrentSACD, RecurrentTD3
from sb3_recurrent_offpolicy.common.history import HistoryInputs
from sb3_recurrent_offpolicy.common.recurrent import HistoryEncoder, SquashedGaussianActor
from sb3_recurrent_offpolicy.common.utils import NonFiniteLossError, critic_loss, frozen
from sb3_recurrent_offpolicy.rsac.rsac import actor_loss, entropy_coef_loss

ALGOS = [RecurrentTD3, RecurrentSAC, RecurrentSACD]


def test_squashed_gaussian_log_prob_matches_torch_distributions():
    th.manual_seed(0)
    encoder = HistoryEncoder((3,), 2, HistoryInputs.parse("oa"), "", "gru", 8)
    actor = SquashedGaussianActor(encoder, 2, [16, 16])
    obs, prev_actions = th.randn(4, 6, 3), th.rand(4, 6, 2) * 2 - 1
    memory = actor.memory(obs, prev_actions)

    th.manual_seed(1)
    actions, log_prob = actor.act_with_log_prob(memory, obs)
    th.manual_seed(1)  # the same noise, drawn again by hand
    mean, log_std = (x.double() for x in actor._gaussian(memory, obs))
    pre_tanh = mean + log_std.exp() * th.randn(mean.shape).double()
    gaussian = Normal(mean, log_std.exp())
    # log pi(a) = log N(u; mu, sigma) - log(1 - tanh(u)^2), a = tanh(u), summed over the action dimensions
    by_hand = (gaussian.log_prob(pre_tanh) - th.log1p(-(th.tanh(pre_tanh) ** 2))).sum(-1)
    squashed = TransformedDistribution(gaussian, [TanhTransform()]).log_prob(th.tanh(pre_tanh)).sum(-1)

    assert log_prob.shape == (4, 6) and th.allclose(actions.double(), th.tanh(pre_tanh), atol=1e-6)
    np.testing.assert_allclose(log_prob.detach().numpy(), by_hand.detach().numpy(), rtol=1e-4, atol=1e-4)
    np.testing.assert_allclose(log_prob.detach().numpy(), squashed.detach().numpy(), rtol=1e-4, atol=1e-4)


def test_sac_losses_by_hand():
    mask = th.tensor([[1.0, 1.0, 0.0]])  # the last step is padding
    target = th.tensor([[1.0, 2.0, 9.0]])
    q1, q2 = th.tensor([[2.0, 2.0, 0.0]]), th.tensor([[1.0, 0.0, 0.0]])
    # head 1: (1 + 0) / 2, head 2: (0 + 4) / 2
    assert critic_loss([q1, q2], target, mask).item() == pytest.approx(0.5 + 2.0)

    log_prob, q_pi, alpha = th.tensor([[-1.0, 0.5, 7.0]]), th.tensor([[3.0, 1.0, 7.0]]), th.tensor(0.2)
    # (0.2 * -1 - 3 + 0.2 * 0.5 - 1) / 2
    assert actor_loss(log_prob, q_pi, alpha, mask).item() == pytest.approx((-0.2 - 3.0 + 0.1 - 1.0) / 2)

    log_alpha = th.tensor([0.0], requires_grad=True)
    entropy_coef_loss(log_alpha, -log_prob, -1.0, mask).backward()  # H estimate 1 and -0.5 against the target -1
    assert log_alpha.grad.item() == pytest.approx(((1.0 + 1.0) + (-0.5 + 1.0)) / 2)  # entropy above target: alpha shrinks


def test_frozen_restores_each_parameter_as_it_was():
    params = [th.nn.Parameter(th.zeros(2)), th.nn.Parameter(th.zeros(2), requires_grad=False)]
    with frozen(params):
        assert [p.requires_grad for p in params] == [False, False]
    assert [p.requires_grad for p in params] == [True, False]
    with pytest.raises(RuntimeError), frozen(params):
        raise RuntimeError("restored on errors too")
    assert [p.requires_grad for p in params] == [True, False]


class NanReward(gym.Wrapper):
    """Returns a NaN reward from step ``at`` on (a broken simulator, a division by zero in a reward)."""

    def __init__(self, env: gym.Env, at: int) -> None:
        super().__init__(env)
        self.at, self.t = at, 0

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.t += 1
        return obs, float("nan") if self.t >= self.at else reward, terminated, truncated, info


@pytest.mark.parametrize("algo", ALGOS)
def test_a_nan_reward_stops_training_at_the_first_update_and_names_the_fix(algo):
    model = algo("MlpLstmPolicy", NanReward(cue_env(algo), at=5), **tiny())
    before = [p.detach().clone() for p in model.policy.parameters()]
    with pytest.raises(NonFiniteLossError, match=r"critic_loss = nan at update 1 .*VecCheckNan"):
        model.learn(60)
    assert model._n_updates == 1
    for old, new in zip(before, model.policy.parameters()):
        assert th.equal(old, new), "the update with the non-finite loss is not applied"
    assert math.isfinite(float(model.predict(np.zeros(2, np.float32))[0].flatten()[0]))
