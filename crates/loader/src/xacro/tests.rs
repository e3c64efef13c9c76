//! The xacro language, case by case (many ported from ROS xacro's `test/test_xacro.py`),
//! each asserting the exact expansion.
