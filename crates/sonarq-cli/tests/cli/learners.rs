//! Every learner through the binaries: `train --learner` then `eval --agent`, which reads the
//! learner's kind from the checkpoint.

use crate::common;

#[test]
fn train_learner_then_eval_agent_reads_the_kind_from_the_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["grid", "linear", "grow"] {
        let out = dir.path().join(name);
        let o = common::train(&[
            "--learner",
            name,
            "--steps",
            "2000",
            "--record",
            "off",
            "--quiet",
            "--out",
            &out.display().to_string(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s = common::summary(&out);
        assert_eq!(s["learner"], name);
        assert!(s["clusters"].is_null());
        let (header, rows) = common::metrics(&out);
        assert_eq!(common::column(&header, &rows, "steps").iter().sum::<f64>(), 2000.0);
        let config = std::fs::read_to_string(out.join("config.toml")).unwrap();
        assert!(config.contains(&format!("learner = \"{name}\"")), "{config}");
        let eval_out = dir.path().join(format!("{name}-eval"));
        let o = common::eval(&[
            "--agent",
            &out.join("agent.json").display().to_string(),
            "--steps",
            "500",
            "--quiet",
            "--out",
            &eval_out.display().to_string(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(common::summary(&eval_out)["learner"], name);
    }
    let o = common::train(&["--learner", "dqn", "--steps", "5"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("dqn"), "{err}");
}
