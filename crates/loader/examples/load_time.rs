//! Prints how long each file given on the command line takes to load.
fn main() {
    for f in std::env::args().skip(1) {
        let t = std::time::Instant::now();
        let r = armature_loader::load(&f, &armature_loader::LoadOptions::default());
        println!(
            "{:8.1} ms {f} {}",
            t.elapsed().as_secs_f64() * 1e3,
            r.map(|l| format!(
                "{} nodes, {} warnings",
                l.scene.node_count(),
                l.warnings.len()
            ))
            .unwrap_or_else(|e| e.to_string())
        );
    }
}
