# The helpers shared by every test folder (sens_test/*.hpp), tested themselves: they must fail on
# NaN, on a size mismatch and on an empty result.
sens_add_test(test_support SOURCES test_compare.cpp)
