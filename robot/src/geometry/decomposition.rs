//! Convex decompositions of concave meshes (parry's VHACD), kept in a cache folder so that a
//! robot loads in milliseconds after its first load: a decomposition takes a tenth of a second
//! to a second per mesh, and every `harness run`, `harness scene` and sweep loads the robot.
//!
//! VHACD is deterministic (no threads, no randomness), so a cached decomposition is the one
//! that would be computed: the parts' points and triangles are stored with every digit
//! (`{:?}` prints an f64 that parses back to the same bits) and rebuilt by the same calls
//! (`SharedShape::convex_mesh`, `SharedShape::compound`). The key hashes the mesh's points and
//! triangles (after scaling), the resolution and parry's version; a cache file that cannot be
//! read or written is ignored and the decomposition computed.

use std::path::PathBuf;

use parry3d_f64::math::Vector as V3;
use parry3d_f64::shape::SharedShape;
use parry3d_f64::transformation::vhacd::{VHACD, VHACDParameters};

/// What the cache key includes besides the mesh: the decomposition's code and settings.
const VERSION: &str = "parry3d-f64 0.31 vhacd exact-hulls v1";

/// Parts of a decomposition: each a convex part's points and triangles.
type Parts = Vec<(Vec<V3>, Vec<[u32; 3]>)>;

/// The folder of the cache: `CP_HARNESS_CACHE` when set, else `cp-harness-decompositions`
/// in the system's temporary folder.
fn folder() -> PathBuf {
    std::env::var_os("CP_HARNESS_CACHE")
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("cp-harness-decompositions"))
}

/// FNV-1a over the mesh, the resolution and [`VERSION`].
fn key(vertices: &[V3], triangles: &[[u32; 3]], resolution: u32) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for b in bytes {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    eat(VERSION.as_bytes());
    eat(&resolution.to_le_bytes());
    for v in vertices {
        for c in [v.x, v.y, v.z] {
            eat(&c.to_bits().to_le_bytes());
        }
    }
    for t in triangles {
        for i in t {
            eat(&i.to_le_bytes());
        }
    }
    format!("{h:016x}")
}

fn write(parts: &Parts) -> String {
    let mut out = String::new();
    for (points, triangles) in parts {
        out.push_str(&format!("part {} {}\n", points.len(), triangles.len()));
        for p in points {
            out.push_str(&format!("{:?} {:?} {:?}\n", p.x, p.y, p.z));
        }
        for t in triangles {
            out.push_str(&format!("{} {} {}\n", t[0], t[1], t[2]));
        }
    }
    out
}

fn read(text: &str) -> Option<Parts> {
    let mut lines = text.lines();
    let mut parts = Vec::new();
    while let Some(head) = lines.next() {
        let mut w = head.strip_prefix("part ")?.split(' ');
        let (n, m): (usize, usize) = (w.next()?.parse().ok()?, w.next()?.parse().ok()?);
        let mut points = Vec::with_capacity(n);
        for _ in 0..n {
            let c: Vec<f64> = lines.next()?.split(' ').map(str::parse).collect::<Result<_, _>>().ok()?;
            points.push(V3::new(*c.first()?, *c.get(1)?, *c.get(2)?));
        }
        let mut triangles = Vec::with_capacity(m);
        for _ in 0..m {
            let t: Vec<u32> = lines.next()?.split(' ').map(str::parse).collect::<Result<_, _>>().ok()?;
            triangles.push([*t.first()?, *t.get(1)?, *t.get(2)?]);
        }
        parts.push((points, triangles));
    }
    Some(parts)
}

/// The convex decomposition of the mesh (`vertices`, `triangles`) at `resolution`: from the
/// cache when it holds it, else computed (and stored).
pub fn decompose(vertices: &[V3], triangles: &[[u32; 3]], resolution: u32) -> SharedShape {
    let path = folder().join(format!("{}.txt", key(vertices, triangles, resolution)));
    let parts = match std::fs::read_to_string(&path).ok().as_deref().and_then(read) {
        Some(p) => p,
        None => {
            let params = VHACDParameters { resolution, ..Default::default() };
            let parts = VHACD::decompose(&params, vertices, triangles, true)
                .compute_exact_convex_hulls(vertices, triangles);
            // Written next to its place and renamed, so that a reader never sees half a file.
            let tmp = path.with_extension(format!("tmp{}", std::process::id()));
            if std::fs::create_dir_all(folder()).is_ok() && std::fs::write(&tmp, write(&parts)).is_ok() {
                let _ = std::fs::rename(&tmp, &path);
            }
            parts
        }
    };
    let shapes = parts
        .into_iter()
        .filter_map(|(points, triangles)| SharedShape::convex_mesh(points, &triangles))
        .map(|s| (parry3d_f64::math::Pose::IDENTITY, s))
        .collect();
    SharedShape::compound(shapes)
}
