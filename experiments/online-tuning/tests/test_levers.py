

def test_the_fine_tuning_configs_are_ppo_residual_yml_but_for_what_they_say():
    """The three fine-tuning configs (the online-tuning study, "Toward goal 4") are copies of
    agents/ppo_residual.yml; the README's rows compare them, so each may differ from it only in
    its draw of changing courses (and the last in its learning rate)."""
    base = load_config(ROOT / "agents" / "ppo_residual.yml")
    wrapper = "biped_slope_env.benchmark.suite_env.StratifiedTrainEnv"
    for name, change, lr in (("ppo_residual_change", 0.4, 3e-4),
                             ("ppo_residual_change36", 0.25, 3e-4),
                             ("ppo_residual_change_lr", 0.4, 1e-4)):
        cfg = load_config(ROOT / "agents" / f"{name}.yml")
        assert cfg["env_wrapper"] == [[wrapper, {"change_fraction": change,
                                                 "patch_fraction": 0.15}]]
        assert cfg["hyperparams"]["learning_rate"] == lr
        same = {**cfg, "env_wrapper": base["env_wrapper"],
                "hyperparams": {**cfg["hyperparams"], "learning_rate": 3e-4}}
        assert same == base, name
    anchored = load_config(ROOT / "agents" / "ppo_residual_change_anchor.yml")
    assert anchored["anchor_cost"] == 1.0 and "anchor_cost" not in anchored["hyperparams"]
    assert {**anchored, "anchor_cost": 0.0} == load_config(
        ROOT / "agents" / "ppo_residual_change.yml")
    teacher = load_config(ROOT / "agents" / "ppo_residual_change_teacher.yml")  # agents/teacher.py
    assert teacher["privileged_actor"] and not teacher["privileged_critic"]
    assert {**teacher, "privileged_actor": False} == load_config(
        ROOT / "agents" / "ppo_residual_change.yml")
    scratch = load_config(ROOT / "agents" / "ppo_residual_teacher.yml")  # from scratch
    assert {**scratch, "privileged_actor": False} == base and scratch["privileged_actor"]


def test_an_anchor_charges_each_decision_for_leaving_the_parent_policy(
        tiny_run, tiny_config, tmp_path, monkeypatch):
    """``anchor_cost`` (agents/anchor.py): the parent's own action on the observation the policy
    saw is free, any other costs cost × mean((a − a_parent)²) as the env receives them, and the
    observations and gains are untouched; train.py anchors to ``--init-from``'s run, on
    ``--resume`` to the run it began from, and without a parent stops with a one-line error."""
    import numpy as np

    from agents.ppo import make_vec_env

    parent = SB3Policy(str(tiny_run))
    kwargs = {"slope_set": "train", "course_steps": 3}
    plain = make_vec_env(kwargs, 1, seed=4)
    anchored = make_vec_env(kwargs, 1, seed=4, anchor=(str(tiny_run), 2.0))
    obs = plain.reset()
    assert np.array_equal(obs, anchored.reset())
    for other in (False, True, False):
        mine, _ = parent.predict(parent.normalize_obs(obs[0]))
        act = np.clip(mine + (0.3 if other else 0.0), -1, 1)[None].astype(np.float32)
        o1, r1, _, i1 = plain.step(act)
        o2, r2, _, i2 = anchored.step(act)
        want = 2.0 * float(np.mean((act[0] - mine) ** 2))
        assert i2[0]["anchor_cost"] == pytest.approx(want, abs=1e-6)
        assert r1[0] - r2[0] == pytest.approx(want, abs=1e-5)
        assert (want > 0.01) == other
        assert np.array_equal(o1, o2) and i1[0]["gains"] == i2[0]["gains"]
        obs = o1

    raw = yaml.safe_load(tiny_config.read_text())
    raw["BipedSlope-v0"]["anchor_cost"] = 0.5
    cfg = tmp_path / "anchor.yml"
    cfg.write_text(yaml.safe_dump(raw))
    common = ["--timesteps", "64", "--n-envs", "1", "--config", str(cfg), "--eval-freq", "64",
              "--eval-episodes", "1", "--no-progress"]
    assert train.main([*common, "--out", str(tmp_path / "none")]) == 2  # no parent named
    assert not (tmp_path / "none").exists()
    seen = []
    real = train.make_vec_env

    def spy(*args, **kw):
        seen.append(kw.get("anchor"))
        return real(*args, **kw)

    monkeypatch.setattr(train, "make_vec_env", spy)
    assert train.main([*common, "--out", str(tmp_path / "a"), "--init-from", str(tiny_run)]) == 0
    assert train.main([*common[:1], "128", *common[2:], "--out", str(tmp_path / "a"),
                       "--resume"]) == 0
    assert seen == [(str(tiny_run), 0.5)] * 4  # training and evaluation envs, both runs
