"""The instructors' presets in a real database: SQLAlchemy 2 models, plain CRUD functions, Alembic migrations.

SQLite (a file in the data folder) by default, PostgreSQL when `DATABASE_URL` names one. The
schema is created and upgraded by the Alembic migrations in `migrations/`, run at start-up.
"""
