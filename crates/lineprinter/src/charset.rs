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
//! The System/360 **PN** train/chain (PL/I, 60 characters) holds blank,
//! A–Z, 0–9, `$ # @` and the PL/I specials
//! `= + - * / ( ) , . ' % ; : ¬ & | > < _ ?` — every special of AN and HN
//! except the lozenge, and the light marks `: ; _ '` that fill the light end
//! of a tone ramp.
//!
//! umbra's overstrike ramp uses the **PN** set: its 58 ASCII graphics
//! ([`PN_CHAIN`]; `¬` has no ASCII code and is left out). It holds the
//! densest characters `M W # @` for the darkest tones, and the list
//! `& . , - $ * / % # @ ' = ( ) +` sometimes quoted for "the 1403 set" (the
//! union of the AN and HN specials, which no 48-character chain carries).
//! Measured with the AN chain alone, the ramp has a hole between `-`
//! (coverage 0.083) and `-.` (0.138) that `:` fills.

/// The ASCII graphics of the IBM 1403 AN (commercial) print chain, in the
/// order A–Z, 0–9, specials. The blank and the lozenge are not listed.
pub const AN_CHAIN: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789&.-$*/,%#@";

/// The ASCII graphics of the IBM 1403 HN (FORTRAN) print chain, in the order
/// A–Z, 0–9, specials. The blank is not listed.
pub const HN_CHAIN: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789+.)-$*/,(='";

/// The ASCII graphics of the IBM 1403 PN (PL/I, 60-character) print
/// chain: A–Z, 0–9, `$ # @`, then the PL/I specials. The blank and `¬` are
/// not listed.
pub const PN_CHAIN: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789$#@=+-*/(),.'%;:&|><_?";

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
        // 60 characters = blank + 59 graphics; PN's "not" sign is not ASCII.
        assert_eq!(PN_CHAIN.len() + 2, 60);
        for chain in [AN_CHAIN, HN_CHAIN, PN_CHAIN] {
            let mut v = chain.to_vec();
            v.sort_unstable();
            v.dedup();
            assert_eq!(v.len(), chain.len(), "repeated character");
            assert!(chain
                .iter()
                .all(|c| c.is_ascii_graphic() && !c.is_ascii_lowercase()));
        }
        // PN holds every AN and HN graphic.
        assert!(AN_CHAIN
            .iter()
            .chain(HN_CHAIN)
            .all(|c| PN_CHAIN.contains(c)));
    }
}
