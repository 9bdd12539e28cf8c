mod common;
use halftone::*;
#[test]
fn dbg() {
    let seed: u64 = std::env::var("SEED").unwrap().parse().unwrap();
    let m = common::random_scene(seed);
    for (i, p) in m.polyhedra.iter().enumerate() {
        println!("poly {i} {} min {:?} max {:?} nv {}", p.name, p.min, p.max, p.vertices.len());
        for (fi, f) in p.faces.iter().enumerate() { println!("   face {fi} n {:?} cos {}", f.plane.normal, f.plane.normal.dot(m.light)); }
    }
    println!("light {:?} cam {:?} ground {:?}", m.light, m.camera, m.ground);
    let u: f64 = std::env::var("U").unwrap().parse().unwrap();
    let v: f64 = std::env::var("V").unwrap().parse().unwrap();
    let frame = if seed % 3 == 2 { Frame::PLOTTER } else { Frame::PRINTER };
    let view = View::new(&m.camera, frame);
    println!("{:?}", raycast::sample(&m, &view, u, v));
    let r = render::Renderer::new(&m, &view);
    println!("counts {:?} near {}", r.counts(), r.near());
    let s = r.scan(&ScanPlan { lines: vec![v] });
    println!("{}", common::compact(s.line(0).1));
}
