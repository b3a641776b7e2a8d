#pragma once
// The PPE source variants by their fluid.source value (scheme.hpp names the values:
// kSourceNames). A new variant: its file in this folder, its value in Source and
// kSourceNames, and its line here.
#include "source_khayyer_gotoh_2011.hpp"
#include "source_koshizuka_oka_1996.hpp"
#include "source_tanaka_masunaga_2010.hpp"

#include <array>
#include <stdexcept>
#include <string>

namespace scour::fluid::sources {

template <int D>
using Variant = core::Registered<Source, Function<D>>;

template <int D>
inline constexpr std::array kRegistry{
    Variant<D>{Source::Pnd, source_koshizuka_oka_1996<D>},
    Variant<D>{Source::Mixed, source_tanaka_masunaga_2010<D>},
    Variant<D>{Source::HsEcs, source_khayyer_gotoh_2011<D>},
};

template <int D>
Function<D> find(Source source) {
  if (const Function<D> f = core::find_registered(kRegistry<D>, source)) return f;
  throw std::logic_error("no source variant registered for fluid.source = " +
                         std::string(core::name_of(kSourceNames, source)));
}

}  // namespace scour::fluid::sources
