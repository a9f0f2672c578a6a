"""zoo_envs on the simulators: PyBullet occlusion indices, dynamics randomization, MuJoCo meta-RL rewards,
the env checker on every simulator id, and the evaluation entry point with real SB3 models.

Skipped where the optional simulators are not installed. Anything touching MuJoCo runs in a temporary
working directory (MuJoCo may write MUJOCO_LOG.TXT into the cwd).
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import zoo_envs
from zoo_envs import evaluate
from zoo_envs.bullet import BULLET_CLASSES, GENERALIZE_RANGES, ROBUST_RANGES
from zoo_envs.pomdp import OCCLUSION
from zoo_envs.tasks import ParamSpace

pytest.importorskip("pybullet_envs_gymnasium")
pytest.importorskip("mujoco")

pytestmark = [
    pytest.mark.filterwarnings("ignore:.*is different from the unwrapped version"),
    pytest.mark.filterwarnings("ignore:.*observation space (minimum|maximum) value is"),
]

SIMULATOR_FREE = ("Pendulum", "CartPole", "SemiCircle", "Wind", "DelayedCatch", "KeyToDoor")
SIM_IDS = [i for i in zoo_envs.ENV_IDS if not i.startswith(SIMULATOR_FREE)]
BULLET_ROBOTS = tuple(BULLET_CLASSES)


@pytest.fixture(autouse=True)
def _in_tmp_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)


def bullet_core(env: gym.Env):
    """(pybullet client, robot body id, robot) of a made PyBullet env."""
    base = env.unwrapped
    return base._p, base.robot.objects[0], base.robot


def link_dynamics(env: gym.Env) -> list[tuple[float, float]]:
    """(mass, lateral friction) of every link of the robot with mass."""
    p, body, _ = bullet_core(env)
    infos = [p.getDynamicsInfo(body, link) for link in range(-1, p.getNumJoints(body))]
    return [(i[0], i[1]) for i in infos if i[0] > 0]


def seeded_trace(env: gym.Env, seed: int, steps: int = 40) -> list[np.ndarray]:
    """Observations and rewards of a seeded random rollout (one episode at most)."""
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    trace = [obs]
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
        trace += [obs, np.array([reward])]
        if terminated or truncated:
            break
    return trace


# -- every simulator id ----------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", SIM_IDS)
def test_checker_actions_and_seeded_reproduction(env_id: str) -> None:
    env = gym.make(env_id)
    check_env(env, skip_render_check=True)
    assert np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)
    fresh = seeded_trace(gym.make(env_id), 11)
    assert all(np.array_equal(a, b) for a, b in zip(fresh, seeded_trace(gym.make(env_id), 11), strict=True))
    # A reused env re-seeded reproduces too (PyBullet's Ant only up to float noise, about 1e-7).
    reused = gym.make(env_id)
    seeded_trace(reused, 3)
    assert all(np.allclose(a, b, atol=1e-5) for a, b in zip(fresh, seeded_trace(reused, 11), strict=True))
    other = seeded_trace(reused, 12)
    assert len(other) != len(fresh) or not all(np.array_equal(a, b) for a, b in zip(fresh, other))


def test_oracle_ids_append_the_hidden_state() -> None:
    for env_id, oracle_id in zoo_envs.ORACLE_OF.items():
        family = zoo_envs.FAMILY_OF[env_id]
        if family == "pomdp":
            continue  # the oracle is the full observation, checked with the occlusion indices
        env, oracle = gym.make(env_id), gym.make(oracle_id)
        obs, info = env.reset(seed=2)
        obs_o, info_o = oracle.reset(seed=2)
        task = oracle.get_wrapper_attr("task_vector")()
        extra = obs_o.shape[0] - obs.shape[0]
        assert extra == task.shape[0] > 0, env_id
        done_bit = family == "meta" and oracle.get_wrapper_attr("k") > 1  # the done bit stays last
        end = obs_o.shape[0] - int(done_bit)
        assert np.allclose(obs_o[end - extra : end], task), env_id
        env.close()
        oracle.close()


# -- "standard" POMDPs on PyBullet --------------------------------------------------------------------
@pytest.mark.parametrize("robot", BULLET_ROBOTS)
def test_occlusion_indices_match_the_simulator_layout(robot: str) -> None:
    env = gym.make(f"{robot}Oracle-v0")
    obs, _ = env.reset(seed=0)
    p, body, bot = bullet_core(env)
    n_joints, n_feet = len(bot.ordered_joints), len(bot.foot_list)
    assert obs.shape == (8 + 2 * n_joints + n_feet,)
    kept_p, kept_v = set(OCCLUSION[robot]["P"]), set(OCCLUSION[robot]["V"])
    assert kept_v == {3, 4, 5} | {9 + 2 * j for j in range(n_joints)}
    assert kept_p == {0, 1, 2, 6, 7} | {8 + 2 * j for j in range(n_joints)} | set(range(8 + 2 * n_joints, obs.shape[0]))
    # At reset everything is at rest: every kept velocity entry is 0, so the V set holds velocities only.
    assert np.all(obs[sorted(kept_v)] == 0.0) and obs[2] > 0.9
    # Setting one joint's speed moves exactly its speed entry; its angle moves its position entry (and P only).
    before = bot.calc_state()
    for j, joint in enumerate(bot.ordered_joints):
        position = joint.current_position()[0]
        p.resetJointState(body, joint.jointIndex, targetValue=position, targetVelocity=0.7)
        changed = np.flatnonzero(bot.calc_state() != before)
        assert changed.tolist() == [9 + 2 * j], (robot, j)
        p.resetJointState(body, joint.jointIndex, targetValue=position + 0.05, targetVelocity=0.0)
        changed = set(np.flatnonzero(bot.calc_state() != before).tolist())
        assert 8 + 2 * j in changed and changed <= kept_p, (robot, j)  # a moved leg may shift the mean body xy
        p.resetJointState(body, joint.jointIndex, targetValue=position, targetVelocity=0.0)
    env.close()
    full = gym.make(f"{robot}Oracle-v0").reset(seed=4)[0]
    for kept in ("P", "V"):
        partial = gym.make(f"{robot}{kept}-v0")
        assert np.array_equal(partial.reset(seed=4)[0], full[list(OCCLUSION[robot][kept])])
        partial.close()


# -- robust RL and generalization: dynamics ------------------------------------------------------------
def test_bullet_reset_restores_state_but_keeps_dynamics() -> None:
    """The finding BulletDynamics relies on: bodies load once, a reset leaves changeDynamics values alone."""
    env = gym.make("HopperOracle-v0")
    env.reset(seed=0)
    p, body, _ = bullet_core(env)
    p.changeDynamics(body, 3, lateralFriction=0.123, mass=1.5)
    env.step(env.action_space.sample())
    env.reset(seed=1)
    assert bullet_core(env)[1] == body
    assert p.getDynamicsInfo(body, 3)[:2] == pytest.approx((1.5, 0.123))
    env.close()


@pytest.mark.parametrize("robot", sorted(ROBUST_RANGES))
def test_robust_dynamics_ranges_and_mapping(robot: str) -> None:
    plain = gym.make(f"{robot}Oracle-v0")
    plain.reset(seed=0)
    default_masses = np.array([m for m, _ in link_dynamics(plain)])
    default_power = bullet_core(plain)[2].power
    plain.close()
    env = gym.make(f"{robot}Robust-v0")
    space = ParamSpace(ROBUST_RANGES[robot])
    densities = []
    for seed in range(12):
        _, info = env.reset(seed=seed)
        values = info["dynamics"]
        assert set(values) == {"density", "friction"} and space.contains(np.array(list(values.values())))
        densities.append(values["density"])
        now = link_dynamics(env)
        assert all(f == pytest.approx(values["friction"]) for _, f in now)
        masses = np.array([m for m, _ in now])
        assert np.allclose(masses, default_masses * values["density"] / 1000.0, rtol=1e-5)
        assert bullet_core(env)[2].power == default_power
    assert np.ptp(densities) > 100.0
    env.close()


def test_dynamics_hold_for_the_whole_episode_and_change_at_reset() -> None:
    env = gym.make("CheetahRobust-v0")
    _, info = env.reset(seed=5)
    first, dynamics = info["dynamics"], link_dynamics(env)
    steps = 0
    while True:
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        steps += 1
        if steps % 250 == 0:
            assert link_dynamics(env) == dynamics and info["dynamics"] == first
        if terminated or truncated:
            break
    assert steps == 1000 and truncated and not terminated
    _, info = env.reset()
    assert info["dynamics"] != first and link_dynamics(env) != dynamics
    env.close()


@pytest.mark.parametrize("robot", sorted(GENERALIZE_RANGES))
def test_generalization_ranges_and_power(robot: str) -> None:
    defaults = {"Hopper": 0.75, "Cheetah": 0.9}
    for param_range in ("D", "R", "E"):
        env = gym.make(f"{robot}Generalize{param_range}-v0")
        space = ParamSpace(GENERALIZE_RANGES[robot][param_range])
        inner = ParamSpace(GENERALIZE_RANGES[robot]["R"])
        for seed in range(10):
            _, info = env.reset(seed=seed)
            vec = np.array([info["dynamics"][n] for n in space.names])
            assert space.contains(vec)
            assert bullet_core(env)[2].power == pytest.approx(info["dynamics"]["power"])
            if param_range == "D":
                assert info["dynamics"] == {"density": 1000.0, "friction": 0.8, "power": defaults[robot]}
            if param_range == "E":  # each parameter outside the interior of R
                for name, x in zip(space.names, vec):
                    lo, hi = inner.ranges[name][0]
                    assert not lo < x < hi
        env.close()
    spaces = [gym.make(f"{robot}Generalize{r}Oracle-v0").observation_space for r in "DRE"]
    assert spaces[0] == spaces[1] == spaces[2]  # one oracle observation space across D, R and E


def test_generalization_success_is_torso_x_20_once() -> None:
    env = gym.make("HopperGeneralizeR-v0")
    _, info = env.reset(seed=0)
    assert info["is_success"] is False
    p, body, bot = bullet_core(env)
    slider = 0  # the planar hopper's first root joint slides along x
    _, _, _, _, info = env.step(np.zeros(3, np.float32))
    assert not info["is_success"] and info["torso_x"] < 1.0
    p.resetJointState(body, slider, 20.5)
    _, _, _, _, info = env.step(np.zeros(3, np.float32))
    assert info["is_success"] and info["torso_x"] >= 20.0
    p.resetJointState(body, slider, 0.0)
    _, _, _, _, info = env.step(np.zeros(3, np.float32))
    assert info["is_success"] and info["torso_x"] < 20.0  # at least once: sticky
    _, info = env.reset(seed=1)
    assert not info["is_success"]
    env.close()


# -- meta-RL on MuJoCo ----------------------------------------------------------------------------------
def test_meta_mujoco_task_distributions() -> None:
    train = gym.make("CheetahVel-v0").get_wrapper_attr("tasks").tasks
    evals = gym.make("CheetahVel-v0", split="eval").get_wrapper_attr("tasks").tasks
    assert train.shape == (100, 1) and evals.shape == (20, 1)
    assert np.all((train >= 0) & (train <= 3)) and not set(train[:, 0]) & set(evals[:, 0])

    def tasks(env_id: str, **kwargs) -> np.ndarray:
        env = gym.make(env_id, **kwargs)
        out = np.array([env.reset(seed=s)[1]["task"] for s in range(30)])
        env.close()
        return out

    assert set(tasks("CheetahDir-v0")[:, 0]) == {-1.0, 1.0}
    ant = tasks("AntDir-v0")
    assert np.allclose(np.abs(ant), [np.cos(1.0), np.sin(1.0)]) and set(np.sign(ant[:, 1])) == {-1.0, 1.0}
    ant_fb = tasks("AntDir-v0", direction_mode="forward_backward")
    assert np.allclose(np.abs(ant_fb), [1.0, 0.0], atol=1e-12) and set(np.round(ant_fb[:, 0])) == {-1.0, 1.0}
    humanoid = tasks("HumanoidDir-v0")
    angles = np.arctan2(humanoid[:, 1], humanoid[:, 0])
    assert np.allclose(np.linalg.norm(humanoid, axis=1), 1.0) and np.ptp(angles) > 3.0


@pytest.mark.parametrize("env_id", ["CheetahVel-v0", "CheetahDir-v0", "AntDir-v0", "HumanoidDir-v0"])
def test_meta_mujoco_rewards_on_constructed_states(env_id: str) -> None:
    env = gym.make(env_id)
    _, info = env.reset(seed=3)
    task = info["task"]
    robot = env.unwrapped
    rng = np.random.default_rng(0)
    checked = 0
    for t in range(30):
        if t % 10 == 0:  # construct a state: random joint velocities, torso pushed along x and y
            qvel = robot.init_qvel + rng.normal(0.0, 0.5, robot.model.nv)
            qvel[0] += rng.uniform(-2.0, 3.0)
            robot.set_state(robot.data.qpos.copy(), qvel)
        unit = rng.uniform(-1.0, 1.0, env.action_space.shape).astype(np.float32)
        x_before = robot.data.qpos[0]
        _, reward, terminated, _, info = env.step(unit)
        if terminated or info["inner_done"]:
            break
        vx, vy = info["x_velocity"], info.get("y_velocity", 0.0)
        if env_id == "CheetahVel-v0":
            assert np.isclose(vx, (robot.data.qpos[0] - x_before) / robot.dt)
            expected = -abs(vx - task[0]) - 0.05 * np.sum(unit**2)
        elif env_id == "CheetahDir-v0":
            expected = task[0] * vx - 0.05 * np.sum(unit**2)
        elif env_id == "AntDir-v0":
            assert info["reward_survive"] == 1.0 and np.isclose(info["reward_ctrl"], -0.5 * np.sum(unit**2))
            expected = vx * task[0] + vy * task[1] + info["reward_ctrl"] + info["reward_contact"] + 1.0
        else:
            native = 0.4 * unit  # Humanoid's actuators take [-0.4, 0.4]
            assert np.isclose(info["reward_ctrl"], -0.1 * np.sum(native**2), rtol=1e-5)
            expected = 1.25 * (vx * task[0] + vy * task[1]) + info["reward_ctrl"] + info["reward_contact"] + 5.0
        assert np.isclose(reward, expected), (env_id, t)
        checked += 1
    assert checked >= 5
    env.close()


def reference_task_reward(task: np.ndarray, info: dict, forward_weight: float, speed: bool) -> float:
    """The task reward as the wrapper stack computed it, on the v5 env's numpy scalars."""
    w = tuple(float(x) for x in task)
    vx, vy = info["x_velocity"], info.get("y_velocity", 0.0)
    progress = -abs(vx - w[0]) if speed else vx * w[0] + (vy * w[1] if len(w) > 1 else 0.0)
    costs = info.get("reward_ctrl", 0.0) + info.get("reward_contact", 0.0) + info.get("reward_survive", 0.0)
    return float(forward_weight * progress + costs)


@pytest.mark.parametrize(
    ("env_id", "robot", "kwargs", "forward_weight"),
    [
        ("CheetahVelOracle-v0", "HalfCheetah", {"ctrl_cost_weight": 0.05}, 1.0),
        ("AntDirOracle-v0", "Ant", {}, 1.0),
        ("HumanoidDirOracle-v0", "Humanoid", {}, 1.25),
    ],
)
def test_velocity_trial_is_the_generic_stack(env_id: str, robot: str, kwargs: dict, forward_weight: float) -> None:
    """One trial step by step vs the bare v5 robot under UnitActions: obs + task + bit, reward, infos, flags."""
    from zoo_envs.mujoco_meta import _v5_class
    from zoo_envs.wrappers import UnitActions, unit_actions

    trial = gym.make(env_id)
    bare = unit_actions(_v5_class(robot)(**kwargs))
    assert isinstance(bare, UnitActions) == (robot == "Humanoid")  # the two others act in [-1, 1] already
    obs, info = trial.reset(seed=5)
    bare_obs, bare_info = bare.reset(seed=5)
    # The task draw used the robot's generator: continue the bare robot from the same state.
    bare.unwrapped.np_random.bit_generator.state = trial.unwrapped.np_random.bit_generator.state
    task = info["task"]
    assert np.array_equal(obs, np.concatenate((bare_obs, task, [0.0]))) and obs.dtype == bare_obs.dtype
    assert {k: v for k, v in info.items() if k not in ("task", "inner_done", "inner_episode")}.keys() == bare_info.keys()
    rng = np.random.default_rng(0)
    speed = robot == "HalfCheetah"  # the CheetahVel id: a target speed
    for _ in range(2 * 200):
        action = rng.uniform(-1.2, 1.2, trial.action_space.shape).astype(np.float32)
        obs, reward, terminated, truncated, info = trial.step(action)
        bare_obs, base_reward, bare_terminated, _, bare_info = bare.step(action)
        assert type(reward) is float and reward == reference_task_reward(task, bare_info, forward_weight, speed)
        assert info["base_reward"] == base_reward and np.array_equal(info["task"], task)
        assert all(np.array_equal(info[k], v) for k, v in bare_info.items())
        if info["inner_done"]:
            if terminated or truncated:
                break
            assert np.array_equal(info["inner_terminal_observation"], np.concatenate((bare_obs, task)))
            bare_obs, _ = bare.reset()  # the trial's inner reset (same task)
        assert np.array_equal(obs, np.concatenate((bare_obs, task, [float(info["inner_done"])])))
        assert not terminated or bare_terminated
    trial.close()
    bare.close()


def test_cheetah_vel_trial_is_two_inner_episodes_on_one_task() -> None:
    env = gym.make("CheetahVelOracle-v0")
    obs, info = env.reset(seed=0)
    task, bits, inner = info["task"], [], []
    for _ in range(400):
        obs, _, terminated, truncated, info = env.step(env.action_space.sample())
        bits.append(obs[-1])
        inner.append(info["inner_done"])
        assert np.allclose(obs[-2], task[0]) and np.array_equal(info["task"], task)
    assert [i for i, b in enumerate(bits) if b] == [199, 399] == [i for i, d in enumerate(inner) if d]
    assert truncated and not terminated
    env.close()


# -- the evaluation entry point with real SB3 models ---------------------------------------------------
@pytest.fixture(scope="module")
def td3_models(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    from stable_baselines3 import TD3

    paths = {}
    for env_id in ("HopperGeneralizeR-v0", "SemiCircle-v0"):
        model = TD3(
            "MlpPolicy", gym.make(env_id), learning_starts=100, train_freq=100, buffer_size=1000,
            batch_size=32, policy_kwargs={"net_arch": [32, 32]}, seed=0,
        )  # fmt: skip
        model.learn(300)
        paths[env_id] = str(tmp_path_factory.mktemp("models") / f"{env_id}.zip")
        model.save(paths[env_id])
    return paths


def test_evaluate_cli_robust_and_generalize(td3_models: dict[str, str], capsys: pytest.CaptureFixture) -> None:
    path = td3_models["HopperGeneralizeR-v0"]
    result = evaluate.main(["--algo", "td3", "--model", path, "--env", "HopperRobust-v0", "--n-tasks", "10"])
    assert result["n_episodes"] == 10 and result["worst10_return"] == min(result["returns"])
    assert result["average_return"] == pytest.approx(np.mean(result["returns"]))
    argv = ["--algo", "td3", "--model", path, "--env", "HopperGeneralizeR-v0", "--n-tasks", "3", "--json", "r.json"]
    gen = evaluate.main(argv)
    assert set(gen) >= {"success_R", "success_E", "interpolation", "extrapolation"}
    assert Path("r.json").exists()
    text = capsys.readouterr().out
    assert "worst10_return" in text and "paper: 2392" in text and "extrapolation" in text


def test_evaluate_meta_model_on_the_eval_tasks(td3_models: dict[str, str]) -> None:
    model = evaluate.load_model("td3", td3_models["SemiCircle-v0"])
    result = evaluate.evaluate(model, "SemiCircle-v0", seed=1)
    assert result["n_episodes"] == 20 and all(0 <= r <= 120 for r in result["returns"])
    assert evaluate.evaluate(model, "SemiCircle-v0", seed=1)["returns"] == result["returns"]  # deterministic


def test_making_the_simulator_envs_prints_no_simulator_noise(tmp_path: Path) -> None:
    import subprocess
    import sys

    code = (
        "import gymnasium as gym, zoo_envs\n"
        "for env_id in ('HopperV-v0', 'CheetahVel-v0', 'CheetahDir-v0'):\n"
        "    env = gym.make(env_id); env.reset(seed=0); env.close()\n"
        "import mujoco; print('restored', mujoco.get_mju_user_warning() is None)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, check=True)
    assert "argv[0]" not in result.stdout, "pybullet's connect prints argv[0]= lines on file descriptor 1"
    assert "settotalmass" not in result.stderr, "MuJoCo's deprecation warning on gymnasium's half_cheetah.xml"
    assert result.stdout.strip().endswith("restored True"), "MuJoCo's warning handler is put back"
