//! JSON schemas of the recorded topics (MCAP `jsonschema` encoding).
//!
//! The `foxglove.*` names are the ones Foxglove renders natively (image, 3D and transform
//! panels); their fields follow the Foxglove schema definitions, reduced to the fields
//! sacpid writes. `sacpid.*` are this crate's own messages: every numeric field can be
//! plotted in Foxglove's Plot panel (e.g. `/sacpid/step.state[6]` is x4).

const TIME: &str = r#"{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}}"#;
const VEC3: &str = r#"{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}}"#;
const QUAT: &str = r#"{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}"#;

fn fill(t: &str) -> String {
    t.replace("$TIME", TIME)
        .replace("$VEC3", VEC3)
        .replace("$QUAT", QUAT)
}

/// `foxglove.CompressedImage`: PNG or JPEG bytes, base64 in JSON.
pub fn compressed_image() -> String {
    fill(
        r#"{"title":"foxglove.CompressedImage","type":"object","properties":{"timestamp":$TIME,"frame_id":{"type":"string"},"data":{"type":"string","contentEncoding":"base64"},"format":{"type":"string","description":"png or jpeg"}}}"#,
    )
}

/// `foxglove.FrameTransform`: the robot frame in the world frame.
pub fn frame_transform() -> String {
    fill(
        r#"{"title":"foxglove.FrameTransform","type":"object","properties":{"timestamp":$TIME,"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":$VEC3,"rotation":$QUAT}}"#,
    )
}

/// `foxglove.PoseInFrame`: the robot pose in the world frame, m and quaternion.
pub fn pose_in_frame() -> String {
    fill(
        r#"{"title":"foxglove.PoseInFrame","type":"object","properties":{"timestamp":$TIME,"frame_id":{"type":"string"},"pose":{"type":"object","properties":{"position":$VEC3,"orientation":$QUAT}}}}"#,
    )
}

/// `foxglove.SceneUpdate` with line primitives only (the tape of the path).
pub fn scene_update() -> String {
    fill(
        r#"{"title":"foxglove.SceneUpdate","type":"object","properties":{"deletions":{"type":"array","items":{"type":"object","properties":{"timestamp":$TIME,"type":{"type":"integer","description":"0 matching id, 1 all"},"id":{"type":"string"}}}},"entities":{"type":"array","items":{"type":"object","properties":{"timestamp":$TIME,"frame_id":{"type":"string"},"id":{"type":"string"},"lifetime":$TIME,"frame_locked":{"type":"boolean"},"lines":{"type":"array","items":{"type":"object","properties":{"type":{"type":"integer","description":"0 line strip, 1 line loop, 2 line list"},"pose":{"type":"object","properties":{"position":$VEC3,"orientation":$QUAT}},"thickness":{"type":"number"},"scale_invariant":{"type":"boolean"},"points":{"type":"array","items":$VEC3},"color":{"type":"object","properties":{"r":{"type":"number"},"g":{"type":"number"},"b":{"type":"number"},"a":{"type":"number"}}}}}}}}}}}"#,
    )
}

/// `sacpid.Step`: one control period (see [`super::msg::StepMsg`]).
pub fn step() -> String {
    r#"{"title":"sacpid.Step","type":"object","properties":{
"episode":{"type":"integer"},"step":{"type":"integer"},"t":{"type":"number","description":"simulated time of the frame, s"},
"state":{"type":["array","null"],"items":{"type":"number"},"description":"s_t = [x1,y1,..,x5,y5,e_c,v_x,v_w]; null when the line is lost"},
"measured":{"type":"object","properties":{"v_x":{"type":"number","description":"m/s"},"v_w":{"type":"number","description":"rad/s"}}},
"gains":{"type":"array","items":{"type":"number"},"description":"K_t = [k_mp,k_mi,k_md,k_cp,k_ci,k_cd]"},
"main":{"type":"object","properties":{"p":{"type":"number"},"i":{"type":"number"},"d":{"type":"number"}},"description":"main PID increments, rad/s"},
"aux":{"type":"object","properties":{"p":{"type":"number"},"i":{"type":"number"},"d":{"type":"number"}},"description":"auxiliary PID increments before eta, rad/s"},
"command":{"type":"object","properties":{"v_x":{"type":"number","description":"m/s"},"w":{"type":"number","description":"rad/s"}}},
"reward":{"type":["number","null"]},"status":{"type":["string","null"]},
"pose":{"type":["object","null"],"properties":{"x":{"type":"number"},"y":{"type":"number"},"theta":{"type":"number"}},"description":"ground truth, m and rad"},
"offset":{"type":["number","null"],"description":"ground-truth lateral offset from the main loop, m"}}}"#
        .replace('\n', "")
}

/// `sacpid.Episode`: an episode's start or end.
pub fn episode() -> String {
    r#"{"title":"sacpid.Episode","type":"object","properties":{"episode":{"type":"integer"},"event":{"type":"string","description":"start, end or interrupted"},"path":{"type":"string"},"controller":{"type":"string"},"seed":{"type":"integer"},"metrics":{"type":["object","null"]}}}"#
        .into()
}

/// `sacpid.Velocity`: measured robot velocities of a frames-only recording.
pub fn velocity() -> String {
    r#"{"title":"sacpid.Velocity","type":"object","properties":{"v_x":{"type":"number","description":"forward speed, m/s"},"v_w":{"type":"number","description":"yaw rate, rad/s"}}}"#
        .into()
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_schema_is_valid_json_with_its_title() {
        for (name, s) in [
            ("foxglove.CompressedImage", super::compressed_image()),
            ("foxglove.FrameTransform", super::frame_transform()),
            ("foxglove.PoseInFrame", super::pose_in_frame()),
            ("foxglove.SceneUpdate", super::scene_update()),
            ("sacpid.Step", super::step()),
            ("sacpid.Episode", super::episode()),
            ("sacpid.Velocity", super::velocity()),
        ] {
            let v: serde_json::Value = serde_json::from_str(&s).expect(name);
            assert_eq!(v["title"], name);
        }
    }
}
