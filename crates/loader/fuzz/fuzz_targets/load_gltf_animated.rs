//! Fuzz target: glTF animations, skins and morph targets. Any bytes given to
//! `armature_loader::load_bytes` must give `Ok` or a typed `Err`; a scene that loads is
//! played: every clip sampled at a few times (clamped and past its end), applied and
//! propagated, every skin's joint matrices and the out-of-scene rig's world matrices
//! computed, never a panic.
#![no_main]

use armature_animation::Player;
use armature_loader::{LoadOptions, load_bytes};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut opts = LoadOptions::default();
    opts.limits.max_buffer_bytes = 64 << 20;
    opts.limits.max_total_buffer_bytes = 64 << 20;
    opts.limits.max_image_pixels = 1 << 20;
    opts.skip_images = true;
    // Well under the RSS limit of the documented runs.
    opts.limits.max_memory_bytes = 256 << 20;
    let Ok(mut loaded) = load_bytes(data, &opts) else {
        return;
    };
    if let Ok(mut player) = Player::new(&loaded.scene, loaded.animations.clone()) {
        for clip in 0..player.clips().len().min(8) {
            let Ok(layer) = player.add_layer(clip) else {
                continue;
            };
            let duration = player.clips()[clip].duration();
            for t in [0.0, 0.5 * duration, duration, duration + 1.0] {
                if player.seek(layer, t).is_ok() {
                    player.evaluate();
                    let _ = player.apply(&mut loaded.scene);
                    loaded.scene.update();
                }
            }
        }
    }
    for skin in &loaded.skins {
        let _ = skin.joint_matrices(&loaded.scene);
    }
    if let Some(rig) = &loaded.unloaded_rig {
        for node in rig.nodes().iter().take(64) {
            let _ = rig.world(node.index, Some(0), 0.5);
        }
    }
});
