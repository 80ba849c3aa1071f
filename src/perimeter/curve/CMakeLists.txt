add_library(perimeter_curve
  arc_length.cpp
  curve.cpp
  curve_sampling.cpp
  expression.cpp
  expression_emit.cpp
  expression_fold.cpp
  expression_function.cpp
  expression_lexer.cpp
  expression_parser.cpp
  expression_polynomial.cpp
  expression_tape.cpp)
target_link_libraries(perimeter_curve PUBLIC perimeter_core PRIVATE perimeter_options)

perimeter_add_test(curve_test curve_test.cpp LIBS perimeter_curve)
perimeter_add_test(expression_test expression_test.cpp LIBS perimeter_curve)
perimeter_add_test(expression_property_test expression_property_test.cpp LIBS perimeter_curve)
perimeter_add_test(curve_sampling_test curve_sampling_test.cpp LIBS perimeter_curve)
perimeter_add_test(arc_length_test arc_length_test.cpp LIBS perimeter_curve)
