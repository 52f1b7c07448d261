#pragma once
// std::expected, from <expected> (GCC 12's libstdc++ with -std=c++23). Clang 14 — which clang-tidy and the
// libFuzzer builds use — cannot compile libstdc++ 12's <expected> (its concepts check needs a newer
// __cpp_concepts), so for that toolchain only, this header supplies the subset of the C++23 interface we use.
// The product (built with GCC) always gets the real std::expected.
#include <version>
#if __has_include(<expected>)
#include <expected>
#endif

#if !defined(__cpp_lib_expected)
#include <exception>
#include <optional>
#include <type_traits>
#include <utility>
#include <variant>

// NOLINTBEGIN: a stand-in for a standard header, written in its naming style.
namespace std {

template <class E>
class unexpected {
 public:
  template <class Err = E>
  constexpr explicit unexpected(Err&& e) : e_(std::forward<Err>(e)) {}
  constexpr const E& error() const& noexcept { return e_; }
  constexpr E& error() & noexcept { return e_; }
  constexpr E&& error() && noexcept { return std::move(e_); }

 private:
  E e_;
};
template <class E>
unexpected(E) -> unexpected<E>;

template <class E>
class bad_expected_access : public exception {
 public:
  const char* what() const noexcept override { return "bad expected access"; }
};

template <class T, class E>
class expected {
 public:
  using value_type = T;
  using error_type = E;

  constexpr expected() requires std::is_default_constructible_v<T> : v_(std::in_place_index<0>) {}
  template <class U = T>
  requires(!std::is_same_v<std::remove_cvref_t<U>, expected> &&
           !std::is_same_v<std::remove_cvref_t<U>, unexpected<E>> &&
           std::is_constructible_v<T, U>) constexpr expected(U&& v)
      : v_(std::in_place_index<0>, std::forward<U>(v)) {}
  template <class G>
  constexpr expected(const unexpected<G>& u) : v_(std::in_place_index<1>, u.error()) {}
  template <class G>
  constexpr expected(unexpected<G>&& u) : v_(std::in_place_index<1>, std::move(u).error()) {}

  constexpr bool has_value() const noexcept { return v_.index() == 0; }
  constexpr explicit operator bool() const noexcept { return has_value(); }
  constexpr T& operator*() & { return std::get<0>(v_); }
  constexpr const T& operator*() const& { return std::get<0>(v_); }
  constexpr T&& operator*() && { return std::get<0>(std::move(v_)); }
  constexpr T* operator->() { return &std::get<0>(v_); }
  constexpr const T* operator->() const { return &std::get<0>(v_); }
  constexpr T& value() & { return check(), std::get<0>(v_); }
  constexpr const T& value() const& { return check(), std::get<0>(v_); }
  constexpr T&& value() && { return check(), std::get<0>(std::move(v_)); }
  constexpr E& error() & { return std::get<1>(v_); }
  constexpr const E& error() const& { return std::get<1>(v_); }
  constexpr E&& error() && { return std::get<1>(std::move(v_)); }
  template <class U>
  constexpr T value_or(U&& d) const& {
    return has_value() ? **this : static_cast<T>(std::forward<U>(d));
  }

 private:
  constexpr void check() const {
    if (!has_value()) throw bad_expected_access<E>();
  }
  std::variant<T, E> v_;
};

template <class E>
class expected<void, E> {
 public:
  using value_type = void;
  using error_type = E;

  constexpr expected() noexcept = default;
  template <class G>
  constexpr expected(const unexpected<G>& u) : e_(u.error()), ok_(false) {}
  template <class G>
  constexpr expected(unexpected<G>&& u) : e_(std::move(u).error()), ok_(false) {}

  constexpr bool has_value() const noexcept { return ok_; }
  constexpr explicit operator bool() const noexcept { return ok_; }
  constexpr void operator*() const noexcept {}
  constexpr void value() const {
    if (!ok_) throw bad_expected_access<E>();
  }
  constexpr const E& error() const& { return *e_; }
  constexpr E& error() & { return *e_; }

 private:
  std::optional<E> e_;
  bool ok_ = true;
};

}  // namespace std
// NOLINTEND
#endif
