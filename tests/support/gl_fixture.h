// A GoogleTest fixture for the GL tier: one headless OpenGL 4.5 context for
// the whole test program (made by the first test that needs it), and a skip
// with the reason where there is none (a failure under SUNLAPSE_REQUIRE_GL).
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "sunlapse/error.h"
#include "sunlapse/gl_context.h"
#include "test_support.h"

namespace sunlapse::test {

class HeadlessGlTest : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        if (context() || !context_error().empty()) return;
        try {
            context() = std::make_unique<gl::HeadlessContext>();
        } catch (const Error& e) {
            context_error() = e.what();
        }
    }
    void SetUp() override {
        if (!context()) SUNLAPSE_NO_GL(context_error());
    }
    static std::unique_ptr<gl::HeadlessContext>& context() {
        static std::unique_ptr<gl::HeadlessContext> c;
        return c;
    }
    static std::string& context_error() {
        static std::string e;
        return e;
    }
};

}  // namespace sunlapse::test
