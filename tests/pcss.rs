//! pcss (BEYOND.md B3) on real GL: contact hardening for both light kinds on the `gaps`
//! stage, with widths near the soft reference's; and a lower MAE against the soft reference
//! than the fixed-width PCF grid at its best width.

mod common;

use shadowlab::app::claims;

#[test]
fn the_penumbra_widens_with_the_gap_and_stays_near_the_soft_references() {
    let _lock = common::gl_lock();
    common::claim_holds(&common::lab(), "B3", claims::beyond::b3_contact_hardening);
}

/// B3's other claim, on the default stage under a 2° sun: PCSS against the soft reference
/// beats every fixed grid PCF kernel from 1x1 to 15x15 (the best fixed width tuned after the
/// fact).
#[test]
fn pcss_beats_the_best_fixed_pcf_width_against_the_soft_reference() {
    let _lock = common::gl_lock();
    common::claim_holds(&common::lab(), "B3", claims::beyond::b3_pcss_beats_fixed_pcf);
}
