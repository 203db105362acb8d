"""The tabletop scene's physics, skills, tutor bodies, rendering and errors."""

from __future__ import annotations

import numpy as np
import pytest

import hri
from hri.cues import angle_between
from hri.errors import HRIError, OptionError
from hri.scenes.tabletop import ModelFileError, PhysicsError, TabletopScene
from hri.scenes.tabletop.motion import Waypoint, execute_joint
from hri.scenes.tabletop.skills import PREGRASP_DZ
from hri.tutor_api import no_cue

IK_TOL = 0.01  # m: a skill's hand goal is reached within 1 cm
NO_CUE = no_cue()


@pytest.fixture
def scene():
    s = TabletopScene(n_tutors=1, point_noise=0.0, gaze_noise=0.0)
    s.reset(seed=0)
    yield s
    s.close()


def _cue(**kw):
    return {**NO_CUE, **kw}


def test_ik_reaches_targets_within_tolerance(scene):
    targets = [
        (0.35, -0.3, 0.03),
        (0.65, 0.3, 0.03),
        (0.5, 0.0, 0.25),
        (0.6, -0.2, 0.12),
        (0.4, 0.25, 0.35),
    ]
    errors = []
    for target in targets:
        execute_joint(scene.world, [Waypoint(np.array(target), None, 0)], 240)
        errors.append(np.linalg.norm(scene.world.arm.ee_pose()[0] - target))
    print("IK errors (m):", np.round(errors, 4))
    assert max(errors) < IK_TOL


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_following_the_oracle_puts_the_target_in_its_bin(seed):
    s = TabletopScene(
        n_tutors=1, n_objects=5, n_bins=3, target="yellow block", destination="white bin"
    )
    obs, infos = s.reset(seed=seed)
    phases = [infos["robot"]["phase_name"]]
    for _ in range(8):
        action = int(np.flatnonzero(obs["tutor_0"]["optimal_actions"])[0])
        obs, rewards, terms, truncs, infos = s.step({"robot": action, "tutor_0": NO_CUE})
        phases.append(infos["robot"]["phase_name"])
        if terms["robot"]:
            break
    s.close()
    assert phases == ["reach", "grasp", "transport", "release", "done"]
    assert rewards["robot"] == pytest.approx(0.99) and infos["robot"]["success"]


def test_reach_puts_the_hand_above_the_object(scene):
    k = 2
    scene.step({"robot": scene.skills.reach(k), "tutor_0": NO_CUE})
    obj = scene.world.object_positions()[k]
    ee = scene.world.arm.ee_pose()[0]
    assert np.linalg.norm(ee - (obj + [0, 0, PREGRASP_DZ])) < IK_TOL


def test_a_grasp_away_from_any_object_holds_nothing(scene):
    obs, *_ = scene.step({"robot": scene.skills.GRASP, "tutor_0": NO_CUE})
    assert obs["robot"]["holding"] == 0
    assert obs["robot"]["gripper"][0] < 0.01  # the fingers closed on air


def test_pointing_ray_starts_at_the_hand_along_the_forearm():
    s = TabletopScene(n_tutors=1, point_noise=0.1)
    s.reset(seed=4)
    k = 1
    obs, *_ = s.step({"robot": 0, "tutor_0": _cue(point=k + 1)})
    row = obs["robot"]["point"][0]
    avatar = s.avatars[0]
    origin, direction = row[1:4], row[4:7]
    forearm = avatar.hand - avatar.elbow
    referent = s.world.object_positions()[k]
    assert row[0] == 1.0
    np.testing.assert_allclose(origin, avatar.hand, atol=1e-6)
    assert angle_between(direction, forearm) < 1e-5
    # the upper arm aims at the referent; the noise bends the elbow
    assert angle_between(avatar.elbow - avatar.shoulder, referent - avatar.shoulder) < 0.5
    assert 0.0 < angle_between(direction, referent - origin) < 0.6
    # the tutor's observation reports the same hand
    np.testing.assert_allclose(obs["tutor_0"]["hand"], avatar.hand, atol=1e-6)
    # without a pointing decision the arm drops back to rest
    s.step({"robot": 0, "tutor_0": NO_CUE})
    np.testing.assert_allclose(avatar.hand, avatar.rest_hand)
    s.close()


def test_noise_free_pointing_passes_through_the_referent(scene):
    k = 4  # the first bin
    obs, *_ = scene.step({"robot": 0, "tutor_0": _cue(point=k + 1, gaze=k + 1)})
    target = scene._referent_positions()[k]
    for kind in ("point", "gaze"):
        row = obs["robot"][kind][0]
        origin, d = row[1:4].astype(float), row[4:7].astype(float)
        miss = np.linalg.norm(np.cross(target - origin, d))
        assert miss < 1e-4, kind


def test_the_head_turns_where_the_tutor_looks():
    s = TabletopScene(n_tutors=1, gaze_noise=0.1)
    s.reset(seed=5)
    obs, *_ = s.step({"robot": 0, "tutor_0": _cue(gaze=2)})
    avatar = s.avatars[0]
    gaze = obs["robot"]["gaze"][0][4:7]
    _, q = s.world.p.getBasePositionAndOrientation(avatar.head_id)
    visor = np.array(s.world.p.getMatrixFromQuaternion(q)).reshape(3, 3)[:, 0]  # local +x in world
    assert angle_between(visor, gaze) < 1e-4
    angles = avatar.joint_angles()
    assert angles["head_pitch"] < -0.3  # looking down at the table
    s.close()


def test_delayed_cues_show_after_the_delay():
    s = TabletopScene(n_tutors=1, cue_delay=2)
    s.reset(seed=0)
    seen = []
    for t in range(3):
        obs, *_ = s.step({"robot": 0, "tutor_0": _cue(point=1) if t == 0 else NO_CUE})
        seen.append(obs["robot"]["point"][0][0])
    s.close()
    assert seen == [0.0, 0.0, 1.0]


def _yellow_pixels(img: np.ndarray) -> int:
    r, g, b = (img[..., c].astype(int) for c in range(3))
    return int(((r - b > 100) & (g - b > 80)).sum())


def _cyan_pixels(img: np.ndarray) -> int:
    r, g, b = (img[..., c].astype(int) for c in range(3))
    return int(((g - r > 80) & (b - r > 80)).sum())


def test_rgb_image_shows_the_pointing_and_gaze_rays():
    s = TabletopScene(n_tutors=1, render_mode="rgb_array", render_width=160, render_height=120)
    s.reset(seed=0)
    before = s.render()
    s.step({"robot": 0, "tutor_0": _cue(point=5, gaze=5)})
    after = s.render()
    s.close()
    assert before.shape == (120, 160, 3) and before.dtype == np.uint8
    print(
        "yellow px",
        _yellow_pixels(before),
        _yellow_pixels(after),
        "cyan px",
        _cyan_pixels(before),
        _cyan_pixels(after),
    )
    assert _yellow_pixels(after) >= 15 + _yellow_pixels(before)
    assert _cyan_pixels(after) >= 15 + _cyan_pixels(before)


def test_ansi_render_summarises_the_scene():
    s = TabletopScene(n_tutors=1, render_mode="ansi")
    s.reset(seed=0)
    s.step({"robot": s.skills.reach(0), "tutor_0": _cue(point=1, feedback=2)})
    text = s.render()
    s.close()
    assert "put red cube into grey bin" in text
    assert "last action: reach:red cube" in text
    assert "tutor_0: point (" in text and "feedback +1" in text


def test_two_scenes_in_one_process_do_not_share_physics():
    a, b = TabletopScene(n_tutors=0), TabletopScene(n_tutors=0)
    a.reset(seed=0)
    b.reset(seed=0)
    assert a.world.p._client != b.world.p._client
    before = b.world.arm.ee_pose()[0]
    a.step({"robot": a.skills.reach(1)})
    np.testing.assert_array_equal(b.world.arm.ee_pose()[0], before)
    assert np.linalg.norm(a.world.arm.ee_pose()[0] - before) > 0.05
    a.close()
    b.close()


def test_reset_with_a_seed_restores_the_same_start():
    s = TabletopScene(n_tutors=1)
    first, _ = s.reset(seed=7)
    s.step({"robot": s.skills.reach(0), "tutor_0": _cue(point=2)})
    other, _ = s.reset(seed=8)
    again, _ = s.reset(seed=7)
    s.close()
    for key in ("ee", "joints", "objects", "bins"):
        np.testing.assert_array_equal(first["robot"][key], again["robot"][key])
    assert not np.array_equal(first["robot"]["objects"], other["robot"]["objects"])


def test_the_demo_channel_drives_the_arm_through_the_skill(scene):
    k = 1
    a = scene.skills.reach(k)
    obs, _, _, _, infos = scene.step({"robot": 0, "tutor_0": _cue(demo=a + 1)})
    obj = scene.world.object_positions()[k]
    assert obs["robot"]["demonstrated"] == 1 and obs["robot"]["last_action"] == a + 1
    assert infos["robot"]["effort"]["demos"] == 1
    assert np.linalg.norm(obs["robot"]["ee"] - (obj + [0, 0, PREGRASP_DZ])) < 0.015


def test_velocity_mode_moves_the_hand_and_grasps():
    s = TabletopScene(n_tutors=1, action_mode="velocity")
    obs, _ = s.reset(seed=0)
    assert s.action_space("robot").shape == (4,)
    start = obs["robot"]["ee"].astype(float)
    obs, *_ = s.step({"robot": np.array([1.0, 0.0, 0.0, -1.0], np.float32), "tutor_0": NO_CUE})
    lagging = obs["robot"]["ee"] - start
    # the hand's target moved 0.3 m/s x 0.1 s = 3 cm; position control follows with a lag
    assert 0.01 < lagging[0] < 0.03
    # the tutors see the skill the command is recognised as
    assert obs["tutor_0"]["last_action"] - 1 in [s.skills.reach(k) for k in range(4)]
    obs, *_ = s.step({"robot": np.array([0.0, 0.0, 0.0, -1.0], np.float32), "tutor_0": NO_CUE})
    moved = obs["robot"]["ee"] - start
    assert moved[0] == pytest.approx(0.03, abs=0.004)
    assert abs(moved[1]) < 0.004 and abs(moved[2]) < 0.004
    assert obs["tutor_0"]["last_action"] - 1 == s.skills.WAIT
    # drive the hand onto object 0 with a proportional controller, then close
    for _ in range(40):
        err = s.world.object_positions()[0] - obs["robot"]["ee"]
        if np.linalg.norm(err) < 0.004:
            break
        cmd = np.clip(err / (0.3 * 0.1), -1, 1)
        obs, *_ = s.step({"robot": np.array([*cmd, -1.0], np.float32), "tutor_0": NO_CUE})
    obs, *_ = s.step({"robot": np.array([0, 0, 0, 1.0], np.float32), "tutor_0": NO_CUE})
    assert obs["robot"]["holding"] == 1
    assert obs["tutor_0"]["last_action"] - 1 == s.skills.GRASP
    for _ in range(2):
        obs, *_ = s.step({"robot": np.array([0, 0, 1.0, 1.0], np.float32), "tutor_0": NO_CUE})
    assert s.world.object_positions()[0][2] > 0.05  # lifted with the hand
    s.close()


def test_a_missing_model_file_is_a_clear_error(tmp_path):
    with pytest.raises(ModelFileError, match=r"panda\.urdf.*does not exist.*model_root") as err:
        hri.make("tabletop/pick-place-v0", model_root=str(tmp_path)).reset(seed=0)
    assert isinstance(err.value, HRIError)


def test_a_broken_model_file_is_a_clear_error(tmp_path):
    (tmp_path / "franka_panda").mkdir()
    (tmp_path / "franka_panda" / "panda.urdf").write_text("<robot name='broken'><link")
    with pytest.raises(ModelFileError, match="could not load the Panda model"):
        TabletopScene(model_root=str(tmp_path)).reset(seed=0)


def test_stepping_a_closed_scene_is_a_physics_error():
    s = TabletopScene(n_tutors=0)
    s.reset(seed=0)
    s.close()
    s.close()  # idempotent
    with pytest.raises(PhysicsError, match="pybullet"):
        s.world.step(1)
    with pytest.raises(PhysicsError, match="resetSimulation"):
        s.reset(seed=0)


def test_unknown_target_and_bad_options_are_option_errors():
    with pytest.raises(OptionError, match="target='purple cone' is not in this scene"):
        hri.make("tabletop/pick-place-v0", target="purple cone")
    with pytest.raises(OptionError, match="n_objects"):
        hri.make("tabletop/pick-place-v0", n_objects=9)
    with pytest.raises(OptionError, match="n_tutors"):
        hri.make("tabletop/pick-place-v0", n_tutors=4)


def test_a_demonstration_in_velocity_mode_is_a_continuous_path():
    s = TabletopScene(n_tutors=1, action_mode="velocity")
    obs, infos = s.reset(seed=2)
    assert infos["robot"]["demo_path"].shape == (0, 4)
    k = 0
    demo = s.skills.reach(k) + 1
    robot_cmd = np.array([0.0, 0.0, -1.0, 1.0], np.float32)  # overridden by the demonstration
    obs, _, _, _, infos = s.step({"robot": robot_cmd, "tutor_0": _cue(demo=demo)})
    path = infos["robot"]["demo_path"]
    goal = s.world.object_positions()[k] + [0, 0, PREGRASP_DZ]
    assert obs["robot"]["demonstrated"] == 1
    assert path.shape[1] == 4 and 30 <= len(path) <= 60  # 240 physics steps, 75-95 % moving
    assert np.linalg.norm(path[-1, :3] - goal) < 0.015
    speeds = np.linalg.norm(np.diff(path[:, :3], axis=0), axis=1) * 60  # m/s
    assert 0.1 < speeds.max() < 2.0
    # the velocity controller goes on from where the demonstration left the hand
    obs, _, _, _, infos = s.step({"robot": np.zeros(4, np.float32), "tutor_0": NO_CUE})
    assert np.linalg.norm(obs["robot"]["ee"] - goal) < 0.015
    assert infos["robot"]["demo_path"].shape == (0, 4)
    s.close()


def test_the_symbolic_state_follows_the_skills():
    s = TabletopScene(n_tutors=0, n_objects=3, n_bins=2)
    obs, _ = s.reset(seed=6)
    space = s.observation_space("robot")["state"]
    seen = [obs["robot"]["state"].tolist()]
    for a in (s.skills.reach(0), s.skills.GRASP, s.skills.over(0), s.skills.RELEASE):
        obs, *_ = s.step({"robot": a})
        assert space.contains(obs["robot"]["state"])
        seen.append(obs["robot"]["state"].tolist())
    s.close()
    # [hand, holding, where_0, where_1, where_2]
    assert seen == [
        [0, 0, 0, 0, 0],
        [1, 0, 0, 0, 0],  # ready to grasp object 0
        [0, 1, 0, 0, 0],  # holding it, lifted
        [4, 1, 0, 0, 0],  # over bin 0 (1 + n + 0)
        [4, 0, 1, 0, 0],  # released: object 0 in bin 0
    ]


def test_sorting_puts_every_object_into_its_shapes_bin():
    s = hri.make("tabletop/sort-v0", n_tutors=1, n_objects=4, n_bins=2, skill_steps=160)
    obs, infos = s.reset(seed=3)
    # cube, block -> grey bin (0); cylinder, sphere -> brown bin (1)
    assert s.subgoals == [(0, 0), (1, 1), (2, 1), (3, 0)]
    assert "red cube, yellow block -> grey bin" in s.task_text()
    np.testing.assert_array_equal(obs["tutor_0"]["goal"], [[0, 4], [1, 5], [2, 5], [3, 4]])
    total, phases = 0.0, [infos["robot"]["phase"]]
    for _ in range(20):
        action = int(np.flatnonzero(obs["tutor_0"]["optimal_actions"])[0])
        obs, rewards, terms, _, infos = s.step({"robot": action, "tutor_0": NO_CUE})
        total += rewards["robot"]
        phases.append(infos["robot"]["phase"])
        if terms["robot"]:
            break
    s.close()
    assert terms["robot"] and infos["robot"]["success"]
    assert len(phases) == 17 and phases[-1] == 16  # 4 skills per object, then done
    assert sorted(set(phases)) == list(range(17))
    assert total == pytest.approx(4 - 0.01 * 16)
    assert obs["robot"]["state"][2:].tolist() == [1, 2, 2, 1]


def test_sort_rejects_a_target():
    with pytest.raises(OptionError, match="apply to task='pick_place'"):
        hri.make("tabletop/sort-v0", target="red cube")
