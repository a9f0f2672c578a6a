"""RecurrentSACD specifics: the expectation-form losses on hand-computed values, one-hot previous actions."""

import math

import numpy as np
import torch as th
from toy_envs import CueEnv

from sb3_recurrent_offpolicy import RecurrentSACD
from sb3_recurrent_offpolicy.rsac.rsac import entropy_coef_loss
from sb3_recurrent_offpolicy.rsacd.rsacd import actor_loss_discrete, soft_value


def test_soft_value_by_hand():
    pi = th.tensor([[0.25, 0.75]])
    q = th.tensor([[1.0, 3.0]])
    alpha = th.tensor(0.1)
    # 0.25 * (1 - 0.1 log 0.25) + 0.75 * (3 - 0.1 log 0.75)
    expected = 0.25 * (1 - 0.1 * math.log(0.25)) + 0.75 * (3 - 0.1 * math.log(0.75))
    assert math.isclose(soft_value(pi, pi.log(), q, alpha).item(), expected, rel_tol=1e-6)


def test_actor_and_entropy_losses_by_hand():
    pi = th.tensor([[[0.5, 0.5], [0.9, 0.1]]])  # (B=1, T=2, |A|=2)
    q = th.tensor([[[2.0, 0.0], [1.0, 5.0]]])
    mask = th.tensor([[1.0, 0.0]])  # the second step is padding
    alpha = th.tensor(0.2)
    # step 0 only: sum_a pi (alpha log pi - Q) = 0.5 (0.2 log .5 - 2) + 0.5 (0.2 log .5 - 0)
    expected = 0.5 * (0.2 * math.log(0.5) - 2.0) + 0.5 * (0.2 * math.log(0.5))
    assert math.isclose(actor_loss_discrete(pi, pi.log(), q, alpha, mask).item(), expected, rel_tol=1e-6)

    log_alpha = th.tensor([0.0], requires_grad=True)
    entropy = th.tensor([[math.log(2), 0.3]])
    loss = entropy_coef_loss(log_alpha, entropy, target_entropy=0.5, mask=mask)
    loss.backward()
    assert math.isclose(log_alpha.grad.item(), math.log(2) - 0.5, rel_tol=1e-6)  # entropy above target: alpha shrinks


def test_previous_actions_are_one_hot_and_zero_at_episode_start():
    model = RecurrentSACD(
        "MlpLstmPolicy",
        CueEnv(discrete=True, horizon=6),
        learning_starts=100,
        batch_size=4,
        context_length=-1,
        policy_kwargs=dict(rnn_hidden_size=8, net_arch=[8]),
    )
    model.learn(12)
    batch = model.replay_buffer.sample(4, context_length=-1)
    assert batch.actions.dtype == th.int64 and batch.actions.shape == (4, 6)
    np.testing.assert_array_equal(batch.prev_actions[:, 0].numpy(), 0.0)
    np.testing.assert_array_equal(batch.prev_actions[:, 1:].argmax(-1).numpy(), batch.actions.numpy())
    assert th.all(batch.prev_actions[:, 1:].sum(-1) == 1.0)
    assert model.replay_buffer.actions.dtype == np.uint8  # a discrete action takes one byte
    assert model.target_entropy == 0.98 * math.log(2)


def test_sampled_actions_follow_the_policy_distribution():
    """The acting path's inverse-CDF draw samples pi(.|h): frequencies of 200k draws match the probabilities."""
    from sb3_recurrent_offpolicy.common.recurrent import CategoricalActor

    log_probs = th.log_softmax(th.tensor([0.1, 2.0, -1.0, 0.5, -3.0]), dim=-1)

    class FixedActor(CategoricalActor):
        def __init__(self) -> None:
            th.nn.Module.__init__(self)

        def log_probs(self, memory: th.Tensor, observations: th.Tensor) -> th.Tensor:
            return log_probs.expand(*memory.shape[:-1], -1)

    th.manual_seed(0)
    draws = FixedActor().act(th.zeros(200_000, 1), th.zeros(0))
    assert draws.shape == (200_000,) and draws.dtype == th.int64
    th.testing.assert_close(th.bincount(draws, minlength=5) / 200_000, log_probs.exp(), atol=0.005, rtol=0)
    assert FixedActor().act(th.zeros(3, 7, 1), th.zeros(0), deterministic=True).eq(1).all()  # the argmax, any batch shape
