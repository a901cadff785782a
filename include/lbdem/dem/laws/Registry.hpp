// The laws a scene can choose by name, in one place (LAMMPS's pair styles). A law is one file in
// laws/ (a struct with kName, read(), stiffness(), energy() and force()) and one line here; the
// scene key takes its name, the pair kernels are instantiated for it at compile time (no virtual
// call, no per-pair branch on the law), and tests/unit/TestLaws.cpp compares its forces after a
// few scripted steps with the stored reference (tests/unit/data/law_reference.csv).
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "lbdem/dem/laws/ElasticTangential.hpp"
#include "lbdem/dem/laws/ViscousTangential.hpp"

namespace lbdem::dem {

template <class... Laws> struct LawList {
    static constexpr std::size_t kSize = sizeof...(Laws);
    static std::vector<std::string> names() { return {Laws::kName...}; }
    /// The index of the law called `name` (kSize: none).
    static std::size_t indexOf(const std::string& name) {
        std::size_t k = 0, found = kSize;
        ((found = (found == kSize && name == Laws::kName) ? k : found, ++k), ...);
        return found;
    }
    template <class Law> static constexpr std::size_t indexOf() {
        std::size_t k = 0, found = kSize;
        ((found = std::is_same_v<Law, Laws> ? k : found, ++k), ...);
        return found;
    }
    /// f.template operator()<Law>() for the law at `index`.
    template <class F> static void with(std::size_t index, F&& f) {
        std::size_t k = 0;
        const bool done = ((k++ == index ? (f.template operator()<Laws>(), true) : false) || ...);
        if (!done) throw std::logic_error("no law with index " + std::to_string(index));
    }
};

// contact.tangential
using TangentialLaws = LawList<ElasticTangentialLaw, ViscousTangentialLaw>;

} // namespace lbdem::dem
