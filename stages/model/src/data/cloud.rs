//! A simulation's point cloud: the object's canonical cloud scaled per axis and resampled to the
//! model's point count.

/// Scales each point per axis and resamples deterministically to `points` points: point
/// ⌊i·n/points⌋ for i in 0..points (evenly spaced when there are more, repeated when fewer; the
/// max pool does not care about repeats).
pub fn prepare_cloud(canonical: &[[f32; 3]], scale: [f64; 3], points: usize) -> Vec<[f32; 3]> {
    let n = canonical.len();
    if n == 0 {
        return Vec::new();
    }
    (0..points)
        .map(|i| {
            let p = canonical[i * n / points];
            [(p[0] as f64 * scale[0]) as f32, (p[1] as f64 * scale[1]) as f32, (p[2] as f64 * scale[2]) as f32]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_per_axis_and_resamples() {
        let c: Vec<[f32; 3]> = (0..4).map(|i| [i as f32, 1.0, -1.0]).collect();
        let same = prepare_cloud(&c, [2.0, 0.5, 3.0], 4);
        assert_eq!(same[3], [6.0, 0.5, -3.0]);
        let fewer = prepare_cloud(&c, [1.0; 3], 2);
        assert_eq!(fewer.iter().map(|p| p[0]).collect::<Vec<_>>(), vec![0.0, 2.0]);
        let more = prepare_cloud(&c, [1.0; 3], 8);
        assert_eq!(more.len(), 8);
        assert_eq!(more[7][0], 3.0);
    }
}
