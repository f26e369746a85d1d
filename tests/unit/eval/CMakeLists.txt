noctua_add_test(eval_test SOURCES disparity_metrics_test.cpp kitti_interpolation_test.cpp error_map_test.cpp regression_test.cpp gt_level_test.cpp
                html_doc_test.cpp range_stats_test.cpp run_report_test.cpp timing_summary_test.cpp LIBS noctua_eval)
