//! Observation and action spaces.
//!
//! Only `Box` spaces exist for now: a dense `f32` array with per-element bounds, the shape every
//! continuous-control term in interplay uses (Gymnasium's `spaces.Box(float32)`).

use thiserror::Error;

/// An invalid space definition.
#[derive(Debug, Error, PartialEq)]
pub enum SpaceError {
    /// `low` / `high` lengths do not equal the product of `shape`.
    #[error("box space: {what} has {got} elements but shape {shape:?} needs {want}")]
    Length {
        /// `"low"` or `"high"`.
        what: &'static str,
        /// Length that was given.
        got: usize,
        /// Product of the shape.
        want: usize,
        /// The shape.
        shape: Vec<usize>,
    },
    /// `low[i] > high[i]` or a NaN bound.
    #[error("box space: element {index}: low {low} is not <= high {high}")]
    Bounds {
        /// Flat element index.
        index: usize,
        /// Lower bound.
        low: f32,
        /// Upper bound.
        high: f32,
    },
}

/// A box of `f32` values: element `i` lies in `[low[i], high[i]]` (bounds may be infinite).
#[derive(Debug, Clone, PartialEq)]
pub struct BoxSpace {
    low: Vec<f32>,
    high: Vec<f32>,
    shape: Vec<usize>,
}

impl BoxSpace {
    /// A box with explicit per-element bounds, checked for length and order.
    pub fn new(low: Vec<f32>, high: Vec<f32>, shape: Vec<usize>) -> Result<Self, SpaceError> {
        let want: usize = shape.iter().product();
        for (what, v) in [("low", &low), ("high", &high)] {
            if v.len() != want {
                let shape = shape.clone();
                return Err(SpaceError::Length {
                    what,
                    got: v.len(),
                    want,
                    shape,
                });
            }
        }
        for (index, (&l, &h)) in low.iter().zip(&high).enumerate() {
            if l.is_nan() || h.is_nan() || l > h {
                return Err(SpaceError::Bounds {
                    index,
                    low: l,
                    high: h,
                });
            }
        }
        Ok(Self { low, high, shape })
    }

    /// A 1-D box of `dim` elements, all in `[low, high]`.
    pub fn uniform(dim: usize, low: f32, high: f32) -> Result<Self, SpaceError> {
        Self::new(vec![low; dim], vec![high; dim], vec![dim])
    }

    /// A 1-D unbounded box of `dim` elements.
    pub fn unbounded(dim: usize) -> Self {
        Self {
            low: vec![f32::NEG_INFINITY; dim],
            high: vec![f32::INFINITY; dim],
            shape: vec![dim],
        }
    }

    /// Lower bounds, flat.
    pub fn low(&self) -> &[f32] {
        &self.low
    }

    /// Upper bounds, flat.
    pub fn high(&self) -> &[f32] {
        &self.high
    }

    /// Shape of one element of the space.
    pub fn shape(&self) -> &[usize] {
        &self.shape
    }

    /// Number of scalars in one element (product of the shape).
    pub fn flat_dim(&self) -> usize {
        self.low.len()
    }

    /// This 1-D box widened to `width` elements: the added elements are pinned to `[0, 0]`
    /// (the padding of an agent's row in an env whose agents have different widths).
    pub fn padded(&self, width: usize) -> BoxSpace {
        let pad = width.saturating_sub(self.flat_dim());
        let grow = |v: &[f32]| {
            v.iter()
                .copied()
                .chain(std::iter::repeat_n(0.0, pad))
                .collect()
        };
        BoxSpace {
            low: grow(&self.low),
            high: grow(&self.high),
            shape: vec![self.flat_dim() + pad],
        }
    }

    /// Whether `x` (flat) lies inside the box.
    pub fn contains(&self, x: &[f32]) -> bool {
        x.len() == self.flat_dim()
            && x.iter()
                .zip(&self.low)
                .zip(&self.high)
                .all(|((v, l), h)| *v >= *l && *v <= *h)
    }

    /// Clamps a batch of flat elements (`x.len()` a multiple of `flat_dim`) into the box in place.
    pub fn clip_batch(&self, x: &mut [f32]) {
        let d = self.flat_dim().max(1);
        for row in x.chunks_mut(d) {
            for ((v, l), h) in row.iter_mut().zip(&self.low).zip(&self.high) {
                *v = v.clamp(*l, *h);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padding_pins_the_added_elements_to_zero() {
        let b = BoxSpace::uniform(2, -1.0, 3.0).expect("valid").padded(4);
        assert_eq!(b.low(), [-1.0, -1.0, 0.0, 0.0]);
        assert_eq!(b.high(), [3.0, 3.0, 0.0, 0.0]);
        assert_eq!(b.shape(), [4]);
        let mut x = [5.0, -2.0, 0.7, -0.1];
        b.clip_batch(&mut x);
        assert_eq!(x, [3.0, -1.0, 0.0, 0.0]);
        assert_eq!(BoxSpace::unbounded(3).padded(2), BoxSpace::unbounded(3));
    }

    #[test]
    fn rejects_bad_lengths_and_bounds() {
        let e = BoxSpace::new(vec![0.0], vec![1.0, 2.0], vec![2]).unwrap_err();
        assert_eq!(
            e,
            SpaceError::Length {
                what: "low",
                got: 1,
                want: 2,
                shape: vec![2]
            }
        );
        let e = BoxSpace::new(vec![0.0, 3.0], vec![1.0, 2.0], vec![2]).unwrap_err();
        assert_eq!(
            e,
            SpaceError::Bounds {
                index: 1,
                low: 3.0,
                high: 2.0
            }
        );
    }

    #[test]
    fn contains_and_clip() {
        let s = BoxSpace::uniform(2, -1.0, 1.0).unwrap();
        assert!(s.contains(&[0.5, -1.0]));
        assert!(!s.contains(&[1.5, 0.0]));
        let mut x = [2.0, -3.0, 0.25, 0.0];
        s.clip_batch(&mut x);
        assert_eq!(x, [1.0, -1.0, 0.25, 0.0]);
        assert_eq!(BoxSpace::unbounded(3).flat_dim(), 3);
    }
}
