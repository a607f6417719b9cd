//! `sacpid sim-robot`: the simulator as a robot process ([`crate::deploy::sim_robot`]); at
//! the end of the episode the result (the fields of an `eval --json` row, and the episode's
//! own) as one JSON object to `--result` or stderr.

use crate::config::Config;
use crate::deploy::sim_robot::{self, SimRobotSpec};
use anyhow::Result;
use std::path::PathBuf;

/// Options of `sacpid sim-robot`.
#[derive(Debug, Clone)]
pub struct SimRobotArgs {
    pub spec: SimRobotSpec,
    pub result: Option<PathBuf>,
}

pub fn run(cfg: &Config, args: &SimRobotArgs) -> Result<()> {
    crate::interrupt::install();
    let m = sim_robot::run(cfg, &args.spec)?;
    let track = crate::track::Track::load(&args.spec.path)?;
    let row = crate::evaluate::summarise(&track.name, "remote", None, std::slice::from_ref(&m));
    let mut json = serde_json::to_value(&row)?;
    let episode = serde_json::to_value(&m)?;
    if let (Some(o), serde_json::Value::Object(e)) = (json.as_object_mut(), episode) {
        for (k, v) in e {
            o.entry(k).or_insert(v);
        }
    }
    let text = serde_json::to_string(&json)?;
    match &args.result {
        Some(f) => crate::atomic::write(f, format!("{text}\n").as_bytes())?,
        None => eprintln!("{text}"),
    }
    if crate::interrupt::requested() {
        return Err(crate::error::Interrupted("the episode was cut".into()).into());
    }
    Ok(())
}
