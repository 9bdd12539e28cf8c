//! The print chain: which characters a line printer can strike.
//!
//! The IBM 1403 carried its type on an interchangeable chain (later a
//! train). The two 48-character arrangements of the 1401 era are the
//! commercial **A** chain ("AN", the one most printers carried and the one
//! the Computer History Museum's 1403s still run) and the FORTRAN **H**
//! chain ("HN"). Both hold blank, A–Z, 0–9 and eleven specials:
//!
//! | chain | specials |
//! |-------|----------|
//! | AN    | `& . ⌑ - $ * / , % # @` (⌑ = square lozenge) |
//! | HN    | `+ . ) - $ * / , ( = '` |
//!
//! umbra's overstrike ramp uses the **AN** chain: its 46 ASCII graphics
//! ([`AN_CHAIN`]; the lozenge has no ASCII code and is left out). It holds
//! the densest characters `M W # @`, which the darkest tones need. The list
//! `& . , - $ * / % # @ ' = ( ) +` sometimes quoted for "the 1403 set" is the
//! union of AN and HN specials: no single 48-character chain carries it.

/// The ASCII graphics of the IBM 1403 AN (commercial) print chain, in the
/// order A–Z, 0–9, specials. The blank and the lozenge are not listed.
pub const AN_CHAIN: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789&.-$*/,%#@";

/// The ASCII graphics of the IBM 1403 HN (FORTRAN) print chain, in the order
/// A–Z, 0–9, specials. The blank is not listed.
pub const HN_CHAIN: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789+.)-$*/,(='";

/// The printable ASCII graphics (0x21..=0x7E), the candidates of the
/// single-character terminal ramp.
pub fn printable_ascii() -> impl Iterator<Item = u8> {
    0x21u8..=0x7e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chains_have_47_graphics_with_blank_and_lozenge() {
        // 48 characters = blank + 47 graphics; AN's lozenge is not ASCII.
        assert_eq!(AN_CHAIN.len() + 2, 48);
        assert_eq!(HN_CHAIN.len() + 1, 48);
        for chain in [AN_CHAIN, HN_CHAIN] {
            let mut v = chain.to_vec();
            v.sort_unstable();
            v.dedup();
            assert_eq!(v.len(), chain.len(), "repeated character");
            assert!(chain.iter().all(|c| c.is_ascii_graphic() && !c.is_ascii_lowercase()));
        }
    }
}
