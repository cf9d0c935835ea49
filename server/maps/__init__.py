"""MAPS, the Multi-Agent Planning System (Tews & Wyeth, RoboCup'98): potential-field planning."""
