// The strict readers of request parts: query parameters, JSON nesting, catalogue CSV.
#include <catch2/catch.hpp>

#include "jobs/api.hpp"
#include "jobs/catalogue_csv.hpp"
#include "jobs/problem.hpp"
#include "jobs/query.hpp"

using namespace rockdem::jobs;

namespace {

/// The fields a Problem names, in order.
std::vector<std::string> fields_of(const std::function<void()>& f, int expected_status) {
    try {
        f();
    } catch (const Problem& p) {
        CHECK(p.status == expected_status);
        std::vector<std::string> out;
        for (const auto& e : p.errors) out.push_back(e.field);
        return out;
    }
    FAIL("no Problem thrown");
    return {};
}

}  // namespace

TEST_CASE("query parameters are typed, ranged, known and single", "[service][query]") {
    QueryParams ok{{"limit", "5"}, {"phase", "pre"}, {"tc", "2.5"}};
    Query q(ok, {"limit", "phase", "tc", "offset"});
    CHECK(q.integer("limit", 100, 1, 10) == 5);
    CHECK(q.integer("offset", 7, 0, 10) == 7);  // absent → fallback
    CHECK(q.choice("phase", "all", {"pre", "post", "all"}) == "pre");
    CHECK(q.number("tc", 0, 10, true) == Approx(2.5));
    CHECK_NOTHROW(q.finish());

    QueryParams bad{{"limit", "0"}, {"offset", "1x"}, {"phase", "during"}, {"tc", "0"}, {"what", "1"}, {"tc2", "a"}, {"tc2", "b"}};
    auto fields = fields_of([&] {
        Query b(bad, {"limit", "offset", "phase", "tc", "tc2"});
        b.integer("limit", 1, 1, 10);
        b.integer("offset", 0, 0, 10);
        b.choice("phase", "all", {"pre", "post", "all"});
        b.number("tc", 0, 10, true);
        b.finish();
    }, 422);
    CHECK(fields == std::vector<std::string>{"tc2", "what", "limit", "offset", "phase", "tc"});

    CHECK(fields_of([] {
        QueryParams none;
        Query r(none, {"tc"});
        r.require("tc", "a correlation time");
        r.finish();
    }, 422) == std::vector<std::string>{"tc"});
    CHECK(fields_of([] {
        QueryParams p{{"limit", "99999999999999999999"}, {"tc", "nan"}};
        Query r(p, {"limit", "tc"});
        r.integer("limit", 1, 1, 10);
        r.number("tc", 0, 10);
        r.finish();
    }, 422) == std::vector<std::string>{"limit", "tc"});
}

TEST_CASE("JSON nesting is bounded before parsing, strings excepted", "[service][query]") {
    CHECK_NOTHROW(check_json_depth(R"({"a":{"b":[1,[2]]}})", 4));
    CHECK_THROWS_AS(check_json_depth(R"({"a":{"b":[1,[2]]}})", 3), Problem);
    CHECK_NOTHROW(check_json_depth(R"({"a":"[[[[[[[[\"[[[["})", 1));  // brackets inside a string
    std::string deep(100000, '[');
    CHECK(fields_of([&] { check_json_depth(deep, 32); }, 400) == std::vector<std::string>{"body"});
}

TEST_CASE("catalogue CSV: header, five finite numbers a row, errors name the line", "[service][import]") {
    auto rows = parse_catalogue_csv("t,x,y,z,energy\r\n1,0,0,0,2.5\n\n3.5, 1, -2, 3e2 ,1e-3\n");
    REQUIRE(rows.size() == 2);
    CHECK(rows[1].t == 3.5);
    CHECK(rows[1].y == -2);
    CHECK(rows[1].z == 300);
    CHECK(rows[1].energy == Approx(1e-3));

    CHECK(fields_of([] { parse_catalogue_csv("t,x,y,energy\n1,2,3,4\n"); }, 422) == std::vector<std::string>{"line 1"});
    CHECK(fields_of([] { parse_catalogue_csv("t,x,y,z,energy\n1,2,3,4\n1,2,3,4,inf\n1,2,3,4,5\nx,1,2,3,4\n"); }, 422) ==
          std::vector<std::string>{"line 2", "line 3", "line 5"});
    CHECK(fields_of([] { parse_catalogue_csv(""); }, 422) == std::vector<std::string>{"body"});
    CHECK(fields_of([] { parse_catalogue_csv("t,x,y,z,energy\n"); }, 422) == std::vector<std::string>{"body"});
}
