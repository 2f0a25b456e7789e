#pragma once
// Engine version and the git revision it was built from.
namespace htmsph {
const char* version();
const char* git_revision();
}  // namespace htmsph
