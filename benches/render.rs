//! Scene preview speed (issue 8 item 7): `examples/scenes/speed.json`, a 512 × 512 sphere
//! with one light, Cook-Torrance, a normal map and environment (cube map) reflection;
//! target < 0.3 s on 2 cores, release. Also the same scene deferred. `cargo bench --bench
//! render`; figures in docs/scene.md.

use brdfkit::scene::render::Renderer;
use brdfkit::scene::schema::Pipeline;
use brdfkit::scene::Scene;
use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;

fn speed(c: &mut Criterion) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/speed.json");
    let scene = Scene::load(&file, Some([512, 512])).expect("the speed scene loads");
    let r = Renderer::new(scene).expect("its assets load");
    let mut group = c.benchmark_group("render_512x512_ct_normal_map_reflect");
    group.sample_size(20);
    for p in [Pipeline::Forward, Pipeline::Deferred] {
        group.bench_function(p.name(), |b| b.iter(|| r.render_with(p, &|_| {})));
    }
    group.finish();
    // Loading included: parse, plan, decode the normal map and six faces, then render.
    c.bench_function("load_and_render_512x512", |b| {
        b.iter(|| {
            let s = Scene::load(&file, Some([512, 512])).expect("loads");
            Renderer::new(s).expect("assets").render(&|_| {})
        })
    });
}

criterion_group!(benches, speed);
criterion_main!(benches);
