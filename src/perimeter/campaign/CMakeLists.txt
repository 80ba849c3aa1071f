# perimeter_campaign: Monte-Carlo campaigns of generated scenarios, each
# checked and run (issue 13, item 5; docs/campaign.md).
add_library(perimeter_campaign campaign_spec.cpp campaign_generate.cpp campaign.cpp campaign_output.cpp)
target_link_libraries(perimeter_campaign PUBLIC perimeter_analysis perimeter_io perimeter_sim
                      PRIVATE perimeter_options nlohmann_json::nlohmann_json yaml-cpp)

perimeter_add_test(campaign_test campaign_test.cpp LIBS perimeter_campaign)

# The command as a user runs it (tests/cli/campaign_cli_test.sh).
if(PERIMETER_BUILD_TESTS)
  add_test(NAME campaign_cli_test COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/campaign_cli_test.sh $<TARGET_FILE:perimeter>
           ${PROJECT_SOURCE_DIR})
  set_tests_properties(campaign_cli_test PROPERTIES TIMEOUT 300)
endif()
