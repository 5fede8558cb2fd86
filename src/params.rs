//! Value parsers for flags: each checks its range and says, in one sentence, what a bad value
//! should have been. A leaf: the flags of every layer (the examples' common flags, each
//! technique's parameter struct) use them.

use glam::Vec3;

/// WIDTHxHEIGHT, each side from 1 to 16384.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("'{s}' is not a size: write WIDTHxHEIGHT with each side from 1 to 16384, e.g. 1280x720");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?);
    if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|c| c.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("'{s}' is not X,Y,Z"))?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(Vec3::new(x, y, z)),
        _ => Err(format!("'{s}' is not X,Y,Z with three finite numbers")),
    }
}

pub fn parse_direction(s: &str) -> Result<Vec3, String> {
    let v = parse_vec3(s)?;
    // Scaled by its largest component first: the length of 1e30,-1e30,0 overflows float32.
    let largest = v.abs().max_element();
    (v / largest)
        .try_normalize()
        .filter(|_| largest > 0.0)
        .ok_or_else(|| format!("'{s}' has no direction (it is the zero vector)"))
}

pub fn parse_f32(s: &str) -> Result<f32, String> {
    s.trim().parse::<f32>().ok().filter(|v| v.is_finite()).ok_or_else(|| format!("'{s}' is not a finite number"))
}

pub fn parse_fov(s: &str) -> Result<f32, String> {
    let v = parse_f32(s)?;
    (1.0..=170.0).contains(&v).then_some(v).ok_or_else(|| format!("{v} is outside 1..170 degrees"))
}

pub fn parse_crease(s: &str) -> Result<f32, String> {
    let v = parse_f32(s)?;
    (0.0..=180.0).contains(&v).then_some(v).ok_or_else(|| format!("{v} is outside 0..180 degrees"))
}

/// A number > 0.
pub fn positive(s: &str) -> Result<f32, String> {
    let v = parse_f32(s)?;
    (v > 0.0).then_some(v).ok_or_else(|| format!("{v} must be greater than 0"))
}

/// A number ≥ 0.
pub fn non_negative(s: &str) -> Result<f32, String> {
    let v = parse_f32(s)?;
    (v >= 0.0).then_some(v).ok_or_else(|| format!("{v} must not be negative"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("320x180"), Ok((320, 180)));
        assert!(parse_size("0x0").is_err());
        assert!(parse_size("wide").is_err());
        assert!(parse_size("99999x2").is_err());
    }

    #[test]
    fn vectors() {
        assert_eq!(parse_vec3("1,-2,3.5"), Ok(Vec3::new(1.0, -2.0, 3.5)));
        assert!(parse_vec3("1,2").is_err());
        assert!(parse_vec3("1,2,nan").is_err());
        assert!(parse_direction("0,0,0").is_err());
        let huge = parse_direction("1e30,-1e30,0").unwrap();
        assert!((huge - Vec3::new(1.0, -1.0, 0.0).normalize()).length() < 1e-6, "{huge}");
    }
}
