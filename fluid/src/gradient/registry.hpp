#pragma once
// The pressure-gradient variants by their fluid.gradient value (scheme.hpp names the values:
// kGradientNames). A new variant: its file in this folder, its value in Gradient and
// kGradientNames, and its line here.
#include "gradient_khayyer_gotoh_2008.hpp"
#include "gradient_koshizuka_oka_1996.hpp"
#include "gradient_paper_eq2.hpp"

#include <array>
#include <stdexcept>
#include <string>

namespace scour::fluid::gradients {

template <int D>
using Variant = core::Registered<Gradient, Function<D>>;

template <int D>
inline constexpr std::array kRegistry{
    Variant<D>{Gradient::Paper, gradient_paper_eq2<D>},
    Variant<D>{Gradient::Min, gradient_koshizuka_oka_1996<D>},
    Variant<D>{Gradient::Cmps, gradient_khayyer_gotoh_2008<D>},
};

template <int D>
Function<D> find(Gradient form) {
  if (const Function<D> f = core::find_registered(kRegistry<D>, form)) return f;
  throw std::logic_error("no gradient variant registered for fluid.gradient = " +
                         std::string(core::name_of(kGradientNames, form)));
}

}  // namespace scour::fluid::gradients
