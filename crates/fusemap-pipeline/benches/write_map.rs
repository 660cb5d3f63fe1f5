//! Export speed of a 1 M-point labelled map (the sample room) to each format.
//! The 12.7 M-point run and the Open3D comparison are in `bench/write_vs_open3d.py`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fusemap_io::write_map;

fn bench(c: &mut Criterion) {
    let n = 1_000_000;
    let map = fusemap_pipeline::sample_room::generate(n, 1).expect("sample room");
    let dir = tempfile::tempdir().expect("temporary directory");
    let mut group = c.benchmark_group("write_1M_points");
    group.throughput(Throughput::Elements(n as u64));
    group.sample_size(10);
    for ext in ["glb", "mcap", "ply", "pcd"] {
        let path = dir.path().join(format!("map.{ext}"));
        group.bench_function(ext, |b| {
            b.iter(|| write_map(&path, &map, None).expect("write"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
