#pragma once
// Compile-time lists of types, for the registries of models chosen at run time by name
// (rheology laws, DEM contact laws, drag laws): one `using Laws = TypeList<A, B, C>;` line
// is the registry, and the variant, the name table, the lookup by name and every dispatch are
// generated from it, so that no code path names a particular law in an `else`.
//
// Each type of a name-keyed list has `static constexpr const char* name`.
#include <array>
#include <concepts>  // the registries state what an entry needs as concepts
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>

namespace bridgelb {

template <class... T>
struct TypeList {
    static constexpr std::size_t size = sizeof...(T);
};

namespace detail {
template <class T, class... U>
constexpr std::size_t type_index() {
    constexpr bool hits[] = {std::is_same_v<T, U>..., false};
    std::size_t i = 0;
    while (i < sizeof...(U) && !hits[i]) ++i;
    return i;
}
template <class List, template <class...> class W>
struct apply;
template <class... T, template <class...> class W>
struct apply<TypeList<T...>, W> {
    using type = W<T...>;
};
template <class List, template <class> class W>
struct map;
template <class... T, template <class> class W>
struct map<TypeList<T...>, W> {
    using type = TypeList<W<T>...>;
};
template <std::size_t I, class List>
struct at;
template <std::size_t I, class T, class... U>
struct at<I, TypeList<T, U...>> : at<I - 1, TypeList<U...>> {};
template <class T, class... U>
struct at<0, TypeList<T, U...>> {
    using type = T;
};
}  // namespace detail

/// Position of T in List (List::size when absent; see `in_list`).
template <class T, class List>
inline constexpr std::size_t index_of = 0;
template <class T, class... U>
inline constexpr std::size_t index_of<T, TypeList<U...>> = detail::type_index<T, U...>();
template <class T, class List>
inline constexpr bool in_list = index_of<T, List> < List::size;

/// W<T...> of the list, e.g. apply_t<Laws, std::variant>.
template <class List, template <class...> class W>
using apply_t = typename detail::apply<List, W>::type;
/// TypeList<W<T>...>.
template <class List, template <class> class W>
using map_t = typename detail::map<List, W>::type;
/// The I-th type.
template <std::size_t I, class List>
using type_at = typename detail::at<I, List>::type;
/// std::variant<T...>, in the list's order (so variant::index() is the list position).
template <class List>
using variant_of = apply_t<List, std::variant>;

/// Calls f.template operator()<T>() for each type, in order.
template <class List, class F>
constexpr void for_each_type(F&& f) {
    [&]<class... T>(TypeList<T...>) { (f.template operator()<T>(), ...); }(List{});
}

namespace detail {
template <class List, std::size_t I, class F>
decltype(auto) with_type_at(std::size_t i, F& f) {
    if constexpr (I + 1 == List::size) {
        return f.template operator()<type_at<I, List>>();
    } else {
        if (i == I) return f.template operator()<type_at<I, List>>();
        return with_type_at<List, I + 1>(i, f);
    }
}
}  // namespace detail

/// Calls f.template operator()<T>() for the type at position i and returns its result (every
/// alternative must return the same type): a chain of comparisons the compiler inlines. i
/// must be a position of the list (std::out_of_range otherwise: no position means a type).
template <class List, class F>
decltype(auto) with_type_at(std::size_t i, F&& f) {
    if (i >= List::size)
        throw std::out_of_range("with_type_at: position past the end of the type list");
    return detail::with_type_at<List, 0>(i, f);
}

/// The types' names, in order.
template <class List>
constexpr auto names_of() {
    return []<class... T>(TypeList<T...>) {
        return std::array<const char*, sizeof...(T)>{T::name...};
    }(List{});
}

/// Position of the type called `name`, or List::size when none is.
template <class List>
constexpr std::size_t find_name(std::string_view name) {
    constexpr auto names = names_of<List>();
    for (std::size_t i = 0; i < names.size(); ++i)
        if (name == names[i]) return i;
    return List::size;
}

/// "a, b or c" style list of the names: sep between, last_sep before the last.
template <class List>
std::string join_names(std::string_view sep = ", ", std::string_view last_sep = "") {
    constexpr auto names = names_of<List>();
    std::string s;
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (i > 0) s += (i + 1 == names.size() && !last_sep.empty()) ? last_sep : sep;
        s += names[i];
    }
    return s;
}

}  // namespace bridgelb
