// How a contact's normal force treats the step it begins and ends in: a numerical choice of the
// case (numerics.contact_onset) that a law reads through its LawContext (contact_law.h).
#pragma once

#include <cstdint>

namespace sabodem {

// How the normal force treats the step in which a contact begins and ends (docs/speed-accuracy.md,
// "Contact onset within the step"; linear_spring_dashpot.h).
enum class ContactOnset : std::uint8_t {
  // F_n = max(0, K_n delta + c_n d(delta)/dt) at the step's overlap and half-step velocity: the
  // dashpot's force jumps at first touch, so the error is first order in the step and depends on
  // where in the step the touch falls.
  kStep = 0,
  // The force that moves the pair over the step as the law's damped oscillator does: touch and
  // release inside the step included, the pair's other loads held over the step.
  kExact = 1,
};

}  // namespace sabodem
