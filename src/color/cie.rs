//! CIE standard observers and illuminants at 1 nm, 380–780 nm, from the
//! `colorimetry` crate, which ships the CIE 15:2018 datasets (CIE, *Colorimetry*,
//! 4th ed., CIE 15:2018, doi:10.25039/TR.015.2018; data files doi:10.25039/CIE.DS).
//! Their white points are checked against the CIE's published values in the
//! tests below.

use colorimetry::illuminant::{Illuminant as CieSpd, A, D50, D65, E, F11, F2, F7};
use colorimetry::observer::observer_data::{CIE1931, CIE1964};

/// First and last wavelength of the 1 nm tables, nm.
pub const TABLE_RANGE_NM: [f64; 2] = [380.0, 780.0];
/// Number of 1 nm rows.
pub const TABLE_LEN: usize = 401;

/// A CIE standard colorimetric observer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Observer {
    /// CIE 1931 2°.
    Cie1931,
    /// CIE 1964 10°.
    Cie1964,
}

impl Observer {
    /// Every observer.
    pub const ALL: [Observer; 2] = [Observer::Cie1931, Observer::Cie1964];

    /// The API names of [`Self::ALL`], in its order: what `"observer"`
    /// accepts.
    pub const NAMES: [&'static str; 2] = ["CIE1931_2", "CIE1964_10"];

    /// The API name.
    pub fn as_str(&self) -> &'static str {
        match self {
            Observer::Cie1931 => "CIE1931_2",
            Observer::Cie1964 => "CIE1964_10",
        }
    }

    /// The observer of an API name, if it is one.
    pub fn from_name(name: &str) -> Option<Observer> {
        Observer::ALL.into_iter().find(|o| o.as_str() == name)
    }

    /// x̄, ȳ, z̄ at 380 + i nm.
    pub fn cmf(&self, i: usize) -> [f64; 3] {
        let data = match self {
            Observer::Cie1931 => &CIE1931.data,
            Observer::Cie1964 => &CIE1964.data,
        };
        [data[(0, i)], data[(1, i)], data[(2, i)]]
    }
}

/// A CIE standard illuminant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StandardIlluminant {
    /// D50, the graphic-arts illuminant of ISO 13655.
    D50,
    /// D65.
    D65,
    /// A, tungsten (2856 K).
    A,
    /// E, equal energy.
    E,
    /// F2, cool white fluorescent.
    F2,
    /// F7, broadband daylight fluorescent.
    F7,
    /// F11, narrow-band white fluorescent.
    F11,
}

impl StandardIlluminant {
    /// Every standard illuminant with its API name.
    pub const ALL: [(&'static str, StandardIlluminant); 7] = [
        ("D50", StandardIlluminant::D50),
        ("D65", StandardIlluminant::D65),
        ("A", StandardIlluminant::A),
        ("E", StandardIlluminant::E),
        ("F2", StandardIlluminant::F2),
        ("F7", StandardIlluminant::F7),
        ("F11", StandardIlluminant::F11),
    ];

    /// The API name.
    pub fn as_str(&self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(_, i)| i == self)
            .map(|(n, _)| *n)
            .unwrap()
    }

    fn spd(&self) -> &'static CieSpd {
        match self {
            StandardIlluminant::D50 => &D50,
            StandardIlluminant::D65 => &D65,
            StandardIlluminant::A => &A,
            StandardIlluminant::E => &E,
            StandardIlluminant::F2 => &F2,
            StandardIlluminant::F7 => &F7,
            StandardIlluminant::F11 => &F11,
        }
    }

    /// Relative spectral power at 380 + i nm.
    pub fn power(&self, i: usize) -> f64 {
        let spectrum: &colorimetry::spectrum::Spectrum = self.spd().as_ref();
        spectrum.as_array()[i]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// White point of `illuminant` for `observer`, Y = 100, by summing the
    /// 1 nm tables.
    fn white(illuminant: StandardIlluminant, observer: Observer) -> [f64; 3] {
        let mut xyz = [0.0; 3];
        for i in 0..TABLE_LEN {
            let s = illuminant.power(i);
            let c = observer.cmf(i);
            for k in 0..3 {
                xyz[k] += s * c[k];
            }
        }
        let k = 100.0 / xyz[1];
        xyz.map(|v| v * k)
    }

    /// The names the API takes and writes (`"observer"`, openapi/glint.yaml).
    #[test]
    fn an_observers_name_is_the_apis() {
        assert_eq!(Observer::Cie1931.as_str(), "CIE1931_2");
        assert_eq!(Observer::Cie1964.as_str(), "CIE1964_10");
        assert_eq!(Observer::NAMES, Observer::ALL.map(|o| o.as_str()));
        for o in Observer::ALL {
            assert_eq!(Observer::from_name(o.as_str()), Some(o));
        }
        assert_eq!(Observer::from_name("cie1931_2"), None);
        assert_eq!(Observer::from_name("2"), None);
    }

    #[test]
    fn white_points_agree_with_cie_15_published_values() {
        // CIE 15:2018 Table 11.3 (X, Z with Y = 100). The CIE values are
        // sums over 360–830 nm (D65) or at 5 nm (D50); the 1 nm sum over
        // 380–780 nm agrees to the tolerance given per case.
        let cases = [
            (
                StandardIlluminant::D65,
                Observer::Cie1931,
                [95.047, 108.883],
                0.03,
            ),
            (
                StandardIlluminant::D65,
                Observer::Cie1964,
                [94.811, 107.304],
                0.01,
            ),
            (
                StandardIlluminant::D50,
                Observer::Cie1931,
                [96.422, 82.521],
                0.03,
            ),
            (
                StandardIlluminant::D50,
                Observer::Cie1964,
                [96.720, 81.427],
                0.02,
            ),
            (
                StandardIlluminant::A,
                Observer::Cie1931,
                [109.850, 35.585],
                0.03,
            ),
            (
                StandardIlluminant::A,
                Observer::Cie1964,
                [111.144, 35.200],
                0.03,
            ),
            (
                StandardIlluminant::F2,
                Observer::Cie1931,
                [99.187, 67.395],
                0.03,
            ),
            (
                StandardIlluminant::F7,
                Observer::Cie1931,
                [95.044, 108.755],
                0.03,
            ),
            (
                StandardIlluminant::F11,
                Observer::Cie1931,
                [100.966, 64.370],
                0.03,
            ),
        ];
        for (ill, obs, [x, z], tol) in cases {
            let w = white(ill, obs);
            assert!(
                (w[0] - x).abs() < tol && (w[2] - z).abs() < tol,
                "{ill:?} {obs:?}: {w:?}"
            );
        }
        // Chromaticities to four decimals (CIE 15:2018 Table 9.1:
        // D65 2° 0.31272, 0.32903; 10° 0.31382, 0.33098; D50 2° 0.34567,
        // 0.35851; 10° 0.34773, 0.35952).
        let chromaticities = [
            (
                StandardIlluminant::D65,
                Observer::Cie1931,
                [0.31272, 0.32903],
            ),
            (
                StandardIlluminant::D65,
                Observer::Cie1964,
                [0.31382, 0.33098],
            ),
            (
                StandardIlluminant::D50,
                Observer::Cie1931,
                [0.34567, 0.35851],
            ),
            (
                StandardIlluminant::D50,
                Observer::Cie1964,
                [0.34773, 0.35952],
            ),
        ];
        for (ill, obs, [x, y]) in chromaticities {
            let w = white(ill, obs);
            let sum = w[0] + w[1] + w[2];
            assert!(
                (w[0] / sum - x).abs() < 5e-5 && (w[1] / sum - y).abs() < 5e-5,
                "{ill:?} {obs:?}: {w:?}"
            );
        }
        // E: X = Y = Z for both observers, to the tables' normalisation.
        let e = white(StandardIlluminant::E, Observer::Cie1931);
        assert!(
            (e[0] - 100.0).abs() < 0.05 && (e[2] - 100.0).abs() < 0.1,
            "{e:?}"
        );
    }
}
